#include "robot/perception/yolo_seg.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <mutex>
#include <opencv2/dnn.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "robot/common/checks.hpp"

namespace we::perception {

std::vector<std::string> YoloSegParams::validate() const {
  std::vector<std::string> e;
  if (input_size < 32 || input_size % 32 != 0)
    common::fail(e, "input_size", "must be a multiple of 32, at least 32", input_size);
  if (ring_class < 0) common::fail(e, "ring_class", "must be >= 0", ring_class);
  for (const auto& [name, v] :
       {std::pair{"score_threshold", score_threshold}, std::pair{"nms_iou", nms_iou},
        std::pair{"mask_threshold", mask_threshold}})
    if (!(v > 0.0 && v < 1.0)) common::fail(e, name, "must be within (0, 1)", v);
  return e;
}

Letterbox letterbox_for(int image_width, int image_height, int input_size) {
  Letterbox lb;
  lb.image_width = image_width;
  lb.image_height = image_height;
  lb.scale = std::min(static_cast<double>(input_size) / image_width,
                      static_cast<double>(input_size) / image_height);
  lb.pad_x = 0.5 * (input_size - image_width * lb.scale);
  lb.pad_y = 0.5 * (input_size - image_height * lb.scale);
  return lb;
}

std::vector<YoloSegInstance> decode_yolo_seg(const YoloSegTensors& t, const Letterbox& lb,
                                             const YoloSegParams& params) {
  const auto n_det = static_cast<std::size_t>(t.channels) * static_cast<std::size_t>(t.anchors);
  const auto n_proto = static_cast<std::size_t>(t.coefficients) *
                       static_cast<std::size_t>(t.proto_h) * static_cast<std::size_t>(t.proto_w);
  if (t.channels <= 0 || t.anchors <= 0 || t.detections.size() != n_det)
    throw std::invalid_argument("yolo-seg: detections hold " + std::to_string(t.detections.size()) +
                                " values, not channels x anchors = " + std::to_string(n_det));
  if (t.coefficients <= 0 || t.proto_h <= 0 || t.proto_w <= 0 || t.protos.size() != n_proto)
    throw std::invalid_argument("yolo-seg: protos hold " + std::to_string(t.protos.size()) +
                                " values, not coefficients x h x w = " + std::to_string(n_proto));
  const int classes = t.channels - 4 - t.coefficients;
  if (classes <= params.ring_class)
    throw std::invalid_argument("yolo-seg: " + std::to_string(t.channels) + " channels leave " +
                                std::to_string(classes) + " classes for ring_class " +
                                std::to_string(params.ring_class));
  if (lb.image_width <= 0 || lb.image_height <= 0 || !(lb.scale > 0.0))
    throw std::invalid_argument("yolo-seg: the letterbox has no image");
  auto at = [&](int channel, int anchor) {
    return t.detections[static_cast<std::size_t>(channel) * static_cast<std::size_t>(t.anchors) +
                        static_cast<std::size_t>(anchor)];
  };
  // Boxes in input pixels, kept by the ring's class score.
  std::vector<cv::Rect2d> boxes;
  std::vector<float> scores;
  std::vector<int> anchors;
  for (int a = 0; a < t.anchors; ++a) {
    const float score = at(4 + params.ring_class, a);
    if (!(score >= params.score_threshold)) continue;
    const double cx = at(0, a), cy = at(1, a), w = at(2, a), h = at(3, a);
    boxes.emplace_back(cx - 0.5 * w, cy - 0.5 * h, w, h);
    scores.push_back(score);
    anchors.push_back(a);
  }
  std::vector<int> keep;
  cv::dnn::NMSBoxes(boxes, scores, static_cast<float>(params.score_threshold),
                    static_cast<float>(params.nms_iou), keep);
  std::sort(keep.begin(), keep.end(), [&](int a, int b) { return scores[a] > scores[b]; });

  const cv::Mat protos(t.coefficients, t.proto_h * t.proto_w, CV_32F,
                       const_cast<float*>(t.protos.data()));
  // Proto pixels per input pixel (a quarter: 160 x 160 protos for 640).
  const double sx = static_cast<double>(t.proto_w) / params.input_size;
  const double sy = static_cast<double>(t.proto_h) / params.input_size;
  const double logit = std::log(params.mask_threshold / (1.0 - params.mask_threshold));
  std::vector<YoloSegInstance> out;
  for (int k : keep) {
    cv::Mat coeff(1, t.coefficients, CV_32F);
    for (int c = 0; c < t.coefficients; ++c)
      coeff.at<float>(0, c) = at(4 + classes + c, anchors[k]);
    // The mask logits at proto resolution; sigmoid(x) > m is x > logit(m).
    const cv::Mat product = coeff * protos;
    const cv::Mat logits = product.reshape(1, t.proto_h);
    YoloSegInstance inst;
    inst.score = scores[k];
    const cv::Rect2d& b = boxes[k];
    // The box in the image, through the letterbox.
    const double x0 = std::clamp((b.x - lb.pad_x) / lb.scale, 0.0, double(lb.image_width));
    const double y0 = std::clamp((b.y - lb.pad_y) / lb.scale, 0.0, double(lb.image_height));
    const double x1 =
        std::clamp((b.x + b.width - lb.pad_x) / lb.scale, 0.0, double(lb.image_width));
    const double y1 =
        std::clamp((b.y + b.height - lb.pad_y) / lb.scale, 0.0, double(lb.image_height));
    inst.x = static_cast<int>(std::floor(x0));
    inst.y = static_cast<int>(std::floor(y0));
    inst.width = std::max(0, static_cast<int>(std::ceil(x1)) - inst.x);
    inst.height = std::max(0, static_cast<int>(std::ceil(y1)) - inst.y);
    inst.mask.assign(
        static_cast<std::size_t>(lb.image_width) * static_cast<std::size_t>(lb.image_height), 0);
    // Each image pixel in the box samples the logits bilinearly at its
    // input position; outside the box the mask is zero (YOLO's crop).
    for (int v = inst.y; v < inst.y + inst.height; ++v) {
      for (int u = inst.x; u < inst.x + inst.width; ++u) {
        const double px = ((u + 0.5) * lb.scale + lb.pad_x) * sx - 0.5;
        const double py = ((v + 0.5) * lb.scale + lb.pad_y) * sy - 0.5;
        const int ix = std::clamp(static_cast<int>(std::floor(px)), 0, t.proto_w - 1);
        const int iy = std::clamp(static_cast<int>(std::floor(py)), 0, t.proto_h - 1);
        const int jx = std::min(ix + 1, t.proto_w - 1), jy = std::min(iy + 1, t.proto_h - 1);
        const double fx = std::clamp(px - ix, 0.0, 1.0), fy = std::clamp(py - iy, 0.0, 1.0);
        const double l = (1 - fx) * (1 - fy) * logits.at<float>(iy, ix) +
                         fx * (1 - fy) * logits.at<float>(iy, jx) +
                         (1 - fx) * fy * logits.at<float>(jy, ix) +
                         fx * fy * logits.at<float>(jy, jx);
        if (l > logit)
          inst.mask[static_cast<std::size_t>(v) * static_cast<std::size_t>(lb.image_width) +
                    static_cast<std::size_t>(u)] = 1;
      }
    }
    out.push_back(std::move(inst));
  }
  return out;
}

struct OnnxRingDetector::Impl {
  YoloSegParams params;
  // cv::dnn::Net::forward is not const and keeps per-call buffers.
  mutable std::mutex mutex;
  mutable cv::dnn::Net net;
};

OnnxRingDetector::OnnxRingDetector(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
OnnxRingDetector::~OnnxRingDetector() = default;

std::unique_ptr<OnnxRingDetector> OnnxRingDetector::load(const YoloSegParams& params,
                                                         std::string& error) {
  if (auto errors = params.validate(); !errors.empty())
    throw std::invalid_argument(common::join_errors("yolo-seg model", errors));
  auto impl = std::make_unique<Impl>();
  impl->params = params;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(params.model_path, ec)) {
    error = "the ONNX model '" + params.model_path + "' is not a readable file";
    return nullptr;
  }
  try {
    impl->net = cv::dnn::readNetFromONNX(params.model_path);
  } catch (const cv::Exception& e) {
    // OpenCV's message ends in a newline and names its own source file.
    std::string what = e.err.empty() ? e.what() : e.err;
    while (!what.empty() && (what.back() == '\n' || what.back() == ' ')) what.pop_back();
    error = "OpenCV " CV_VERSION " cannot load the ONNX model '" + params.model_path +
            "': " + what +
            " (if it is a YOLOv8/v11 export: OpenCV 4.6's importer fails on them in parseBias, "
            "a known failure of that version)";
    return nullptr;
  }
  if (impl->net.empty()) {
    error = "cannot load the ONNX model '" + params.model_path + "': OpenCV read an empty network";
    return nullptr;
  }
  impl->net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  impl->net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  return std::unique_ptr<OnnxRingDetector>(new OnnxRingDetector(std::move(impl)));
}

std::optional<RingDetection> OnnxRingDetector::detect(const hal::RgbdFrame& frame) const {
  const int w = frame.intrinsics.width, h = frame.intrinsics.height;
  if (w <= 0 || h <= 0 ||
      frame.rgb.size() != static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 3)
    return std::nullopt;
  const auto& p = impl_->params;
  const Letterbox lb = letterbox_for(w, h, p.input_size);
  // Letterbox: scale, then pad with YOLO's grey (114).
  const cv::Mat rgb(h, w, CV_8UC3, const_cast<std::uint8_t*>(frame.rgb.data()));
  cv::Mat scaled, input(p.input_size, p.input_size, CV_8UC3, cv::Scalar(114, 114, 114));
  cv::resize(rgb, scaled,
             cv::Size(static_cast<int>(std::round(w * lb.scale)),
                      static_cast<int>(std::round(h * lb.scale))));
  scaled.copyTo(input(cv::Rect(static_cast<int>(std::round(lb.pad_x)),
                               static_cast<int>(std::round(lb.pad_y)), scaled.cols, scaled.rows) &
                      cv::Rect(0, 0, p.input_size, p.input_size)));
  // The frame is RGB already, as the network expects: no channel swap.
  const cv::Mat blob = cv::dnn::blobFromImage(input, 1.0 / 255.0, cv::Size(), cv::Scalar(), false);
  std::vector<cv::Mat> outs;
  {
    std::lock_guard lock(impl_->mutex);
    impl_->net.setInput(blob);
    try {
      impl_->net.forward(outs, impl_->net.getUnconnectedOutLayersNames());
    } catch (const cv::Exception&) {
      return std::nullopt;
    }
  }
  YoloSegTensors t;
  for (const auto& o : outs) {
    if (o.dims == 3 && t.detections.empty()) {
      t.channels = o.size[1];
      t.anchors = o.size[2];
      t.detections.assign(o.ptr<float>(), o.ptr<float>() + o.total());
    } else if (o.dims == 4 && t.protos.empty()) {
      t.coefficients = o.size[1];
      t.proto_h = o.size[2];
      t.proto_w = o.size[3];
      t.protos.assign(o.ptr<float>(), o.ptr<float>() + o.total());
    }
  }
  if (t.detections.empty() || t.protos.empty()) return std::nullopt;
  std::vector<YoloSegInstance> found;
  try {
    found = decode_yolo_seg(t, lb, p);
  } catch (const std::invalid_argument&) {
    return std::nullopt;  // not a YOLO-seg network's outputs
  }
  if (found.empty()) return std::nullopt;
  auto& best = found.front();
  RingDetection d;
  d.x = best.x;
  d.y = best.y;
  d.width = best.width;
  d.height = best.height;
  d.confidence = best.score;
  double su = 0.0, sv = 0.0, n = 0.0;
  for (int v = best.y; v < best.y + best.height; ++v)
    for (int u = best.x; u < best.x + best.width; ++u)
      if (best.mask[static_cast<std::size_t>(v) * static_cast<std::size_t>(w) +
                    static_cast<std::size_t>(u)]) {
        su += u;
        sv += v;
        n += 1.0;
      }
  d.ellipse_cx = n > 0 ? su / n : best.x + 0.5 * best.width;
  d.ellipse_cy = n > 0 ? sv / n : best.y + 0.5 * best.height;
  d.mask = std::move(best.mask);
  return d;
}

std::unique_ptr<RingDetector> make_ring_detector(const RingDetectorParams& classical,
                                                 const YoloSegParams& model, std::string& message) {
  if (model.model_path.empty()) {
    message = "classical ring detector";
    return std::make_unique<ClassicalRingDetector>(classical);
  }
  std::string error;
  if (auto onnx = OnnxRingDetector::load(model, error)) {
    message = "ONNX ring detector from " + model.model_path;
    return onnx;
  }
  message = error + "; using the classical ring detector";
  return std::make_unique<ClassicalRingDetector>(classical);
}

}  // namespace we::perception
