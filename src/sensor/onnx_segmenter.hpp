#pragma once
// A Segmenter running any ONNX network whose output is C-class logits (N = 1, C × H × W or H × W × C),
// through InferenceEngine (ONNX Runtime or OpenCV DNN). The paper's DeepLab-ADE20K would run here;
// no such model ships with this repository (docs/sensor.md), CompositeSegmenter is the default.
#include <array>
#include <memory>
#include <string>

#include "sensor/inference_engine.hpp"
#include "sensor/segmenter.hpp"

namespace edgescene::sensor {

struct OnnxSegmenterOptions {
  std::string model;  ///< the .onnx file (required)
  EngineOptions engine{};
  int input_width = 513,
      input_height =
          513;  ///< network input; the frame is resized to it (DeepLab: 513², docs/reference/original-system.md §3.8)
  bool input_nchw = true;               ///< input layout N C H W (PyTorch / most exports); false: N H W C (TF)
  bool output_nchw = true;              ///< logits layout N C H W; false: N H W C
  int output_index = 0;                 ///< which output holds the logits
  std::array<float, 3> mean{0, 0, 0};   ///< input = (rgb − mean) · scale per channel, rgb in 0..255
  std::array<float, 3> scale{1, 1, 1};  ///< e.g. ImageNet: mean 123.7 116.3 103.5, scale 1/58.4 1/57.1 1/57.4
};

class OnnxSegmenter final : public Segmenter {
 public:
  /// Opens the model; throws std::runtime_error (naming the file) when it is missing or invalid, and
  /// std::invalid_argument for a non-positive input size.
  explicit OnnxSegmenter(OnnxSegmenterOptions options);
  ~OnnxSegmenter() override;
  /// Logits on the network's output grid, covering frame.rgb. Throws std::invalid_argument for an empty
  /// or non-RGB image and std::runtime_error for an output that is not 4-D logits.
  ClassLogits segment(const SensorFrame& frame, const Detections& detections) override;
  const OnnxSegmenterOptions& options() const { return options_; }

 private:
  OnnxSegmenterOptions options_;
  std::unique_ptr<InferenceEngine> engine_;
};

}  // namespace edgescene::sensor
