#pragma once

#include <memory>
#include <string>
#include <vector>

#include "robot/perception/ring_detector.hpp"

namespace we::perception {

/// A YOLO segmentation model (Ultralytics YOLOv5/v8/v11-seg export, ONNX).
struct YoloSegParams {
  std::string model_path;        ///< ONNX file; empty: the classical detector
  int input_size = 640;          ///< square network input [px]; the frame is letterboxed into it
  int ring_class = 0;            ///< the class index of a collar
  double score_threshold = 0.5;  ///< class score to keep a box
  double nms_iou = 0.45;         ///< boxes overlapping more are one collar
  double mask_threshold = 0.5;   ///< sigmoid of the mask logit

  std::vector<std::string> validate() const;
};

/// How the frame sits in the network input: input = image * scale + pad.
struct Letterbox {
  double scale = 1.0;
  double pad_x = 0.0, pad_y = 0.0;  ///< [input px]
  int image_width = 0, image_height = 0;
};
Letterbox letterbox_for(int image_width, int image_height, int input_size);

/// The two outputs of a YOLO-seg network, as plain row-major float tensors.
/// detections: [1, 4 + classes + coefficients, anchors] (each anchor a
/// column: cx, cy, w, h in input pixels, class scores, mask coefficients);
/// protos: [1, coefficients, proto_h, proto_w], the prototype masks at a
/// quarter of the input's resolution.
struct YoloSegTensors {
  std::vector<float> detections;
  int channels = 0, anchors = 0;
  std::vector<float> protos;
  int coefficients = 0, proto_h = 0, proto_w = 0;
};

/// One segmented instance in image pixels: box, score, and the mask
/// (image width x height, 1 = object) from sigmoid(coefficients . protos),
/// cropped to the box and mapped back through the letterbox.
struct YoloSegInstance {
  int x = 0, y = 0, width = 0, height = 0;
  double score = 0.0;
  std::vector<std::uint8_t> mask;
};

/// Decodes the outputs: score threshold on `ring_class`, non-maximum
/// suppression (OpenCV's NMSBoxes), masks. Instances come best first. Throws
/// std::invalid_argument when the tensors' sizes do not match their shapes.
std::vector<YoloSegInstance> decode_yolo_seg(const YoloSegTensors& tensors, const Letterbox& lb,
                                             const YoloSegParams& params);

/// The segmentation model behind the detector interface, through OpenCV DNN.
class OnnxRingDetector : public RingDetector {
 public:
  ~OnnxRingDetector() override;
  /// Loads the model; on failure returns nothing and says why in `error`
  /// (the file, and OpenCV's own message).
  static std::unique_ptr<OnnxRingDetector> load(const YoloSegParams& params, std::string& error);
  std::optional<RingDetection> detect(const hal::RgbdFrame& frame) const override;
  std::string_view name() const override { return "onnx"; }

 private:
  struct Impl;
  explicit OnnxRingDetector(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// The configured detector: the ONNX model when `model.model_path` is set and
/// loads, else the classical one. `message` says which, and why the model
/// did not load (a missing file; OpenCV's parse error, with the hint that
/// Debian's OpenCV 4.6 cannot parse YOLOv8/v11 exports).
std::unique_ptr<RingDetector> make_ring_detector(const RingDetectorParams& classical,
                                                 const YoloSegParams& model, std::string& message);

}  // namespace we::perception
