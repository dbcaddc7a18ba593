// Decoding YOLO-seg outputs on synthetic tensors, and a model that cannot be
// loaded falling back to the classical detector.
#include "robot/perception/yolo_seg.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "tests/test_paths.hpp"

namespace we::perception {
namespace {

// Two classes (ring, other), two mask coefficients, 160 x 160 protos for a
// 640 input: proto 0 is +8 inside a disc of radius 12 proto px at proto
// (80, 80) and -8 outside; proto 1 is +8 everywhere.
struct Synthetic {
  YoloSegTensors t;
  void anchor(int a, float cx, float cy, float w, float h, float ring, float other, float c0,
              float c1) {
    const float v[] = {cx, cy, w, h, ring, other, c0, c1};
    for (int c = 0; c < 8; ++c) t.detections[static_cast<std::size_t>(c * t.anchors + a)] = v[c];
  }
  Synthetic() {
    t.channels = 4 + 2 + 2;
    t.anchors = 4;
    t.detections.assign(static_cast<std::size_t>(t.channels * t.anchors), 0.0f);
    t.coefficients = 2;
    t.proto_h = t.proto_w = 160;
    t.protos.resize(2u * 160u * 160u);
    for (int y = 0; y < 160; ++y)
      for (int x = 0; x < 160; ++x) {
        const bool in = (x + 0.5 - 80) * (x + 0.5 - 80) + (y + 0.5 - 80) * (y + 0.5 - 80) < 144;
        t.protos[static_cast<std::size_t>(y * 160 + x)] = in ? 8.0f : -8.0f;
        t.protos[static_cast<std::size_t>(160 * 160 + y * 160 + x)] = 8.0f;
      }
    // The ring around input (320, 320); a weaker duplicate of it; a
    // confident box of the other class; a ring too faint to keep.
    anchor(0, 320, 320, 120, 120, 0.9f, 0.05f, 1.0f, 0.0f);
    anchor(1, 324, 318, 116, 124, 0.7f, 0.05f, 1.0f, 0.0f);
    anchor(2, 100, 500, 60, 60, 0.05f, 0.95f, 0.0f, 1.0f);
    anchor(3, 500, 150, 60, 60, 0.2f, 0.1f, 0.0f, 1.0f);
  }
};

TEST(YoloSeg, DecodesBoxesSuppressesDuplicatesAndBuildsTheMask) {
  const Synthetic s;
  // A 640 x 400 frame: scale 1, 120 px of grey above and below.
  const Letterbox lb = letterbox_for(640, 400, 640);
  EXPECT_DOUBLE_EQ(lb.scale, 1.0);
  EXPECT_DOUBLE_EQ(lb.pad_y, 120.0);
  const auto found = decode_yolo_seg(s.t, lb, {});
  ASSERT_EQ(found.size(), 1u);  // the duplicate went to NMS, the others to the threshold
  const auto& r = found.front();
  EXPECT_FLOAT_EQ(r.score, 0.9f);
  EXPECT_EQ(r.x, 260);
  EXPECT_EQ(r.y, 260 - 120);
  EXPECT_EQ(r.width, 120);
  EXPECT_EQ(r.height, 120);
  ASSERT_EQ(r.mask.size(), 640u * 400u);
  // The disc: radius 12 proto px = 48 input px around input (320, 320),
  // image (320, 200).
  std::size_t area = 0;
  for (int v = 0; v < 400; ++v)
    for (int u = 0; u < 640; ++u)
      if (r.mask[static_cast<std::size_t>(v * 640 + u)]) {
        ++area;
        EXPECT_LT(std::hypot(u + 0.5 - 320, v + 0.5 - 200), 50.0) << u << "," << v;
      }
  EXPECT_NEAR(static_cast<double>(area), 3.14159 * 48 * 48, 0.05 * 3.14159 * 48 * 48);
}

TEST(YoloSeg, TheMaskIsCroppedToItsBox) {
  Synthetic s;
  // Coefficient 1 selects proto 1, positive everywhere: the mask is the box.
  s.anchor(0, 320, 320, 40, 20, 0.9f, 0.0f, 0.0f, 1.0f);
  s.anchor(1, 0, 0, 0, 0, 0.0f, 0.0f, 0.0f, 0.0f);
  const auto found = decode_yolo_seg(s.t, letterbox_for(640, 640, 640), {});
  ASSERT_EQ(found.size(), 1u);
  std::size_t area = 0;
  for (auto m : found.front().mask) area += m;
  EXPECT_EQ(area, 40u * 20u);
}

TEST(YoloSeg, TensorsThatDoNotMatchTheirShapesAreRejected) {
  Synthetic s;
  s.t.detections.pop_back();
  EXPECT_THROW(decode_yolo_seg(s.t, letterbox_for(640, 400, 640), {}), std::invalid_argument);
  Synthetic few;
  YoloSegParams p;
  p.ring_class = 2;  // only classes 0 and 1 exist
  EXPECT_THROW(decode_yolo_seg(few.t, letterbox_for(640, 400, 640), p), std::invalid_argument);
}

TEST(YoloSeg, AModelThatCannotBeLoadedFallsBackToTheClassicalDetector) {
  const test::TempDir dir;
  const auto bad = dir.write("yolo11n-seg.onnx", "this is not a protobuf");
  for (const std::string& path : {bad.string(), (dir.path() / "missing.onnx").string()}) {
    YoloSegParams model;
    model.model_path = path;
    std::string message;
    const auto detector = make_ring_detector({}, model, message);
    ASSERT_NE(detector, nullptr);
    EXPECT_EQ(detector->name(), "classical");
    EXPECT_NE(message.find(path), std::string::npos) << message;
    EXPECT_NE(message.find("classical"), std::string::npos) << message;
  }
  std::string message;
  EXPECT_EQ(make_ring_detector({}, {}, message)->name(), "classical");
}

}  // namespace
}  // namespace we::perception
