#pragma once
// CenterNet-MobileNetV3 (COCO-80, 512 × 512, from @vladmandic/human) as the sensor's RGB detector:
// letterbox to the network input, one run, C++ decoding (3 × 3 peaks, l t r b boxes, score threshold,
// class-wise NMS), COCO classes mapped to the scene taxonomy.
#include <memory>
#include <string>

#include "sensor/inference_engine.hpp"
#include "sensor/person_detector.hpp"

namespace edgescene::sensor {

struct CenterNetOptions {
  std::string model = "third_party/models/centernet.onnx";  ///< scripts/fetch_models writes it there
  EngineOptions engine{};
  int input_size = 512;  ///< the network's square input (model.json)
  int stride = 4;        ///< heatmap cell = 4 input px (the graph's own decoding: mul by 4)
  /// Measured (vtest.avi every 25th frame, 33 frames): persons per frame 7.7 at 0.3 vs 4.4 at 0.5 (the
  /// original's det_thresh, tuned for its SSD); after SensorNode's pose gate (≥ 5 joints, score > 0.35)
  /// 5.3 vs 4.4: 0.3 adds ~1 real (often half-hidden) pedestrian per frame, the gate drops the false
  /// positives it brings (cones, rocks). messi5.jpg: 10 persons at 0.3 (spectators), 1 at 0.5.
  double score_threshold = 0.3;
  double nms_iou = 0.40;   ///< docs/reference/original-system.md §3.1 nms_threshold
  int top_k_persons = 15;  ///< docs/reference/original-system.md §3.1 top_k (launch value)
  int top_k_objects = 15;  ///< same
  int max_peaks = 100;     ///< the graph's own TopK k (100 detections)
};

class CenterNetDetector final : public PersonDetector {
 public:
  /// Opens the model; throws std::runtime_error (naming the file) when it is missing or invalid.
  explicit CenterNetDetector(CenterNetOptions options = {});
  ~CenterNetDetector() override;
  Detections detect(const ImageU8& image) override;
  const CenterNetOptions& options() const { return options_; }

 private:
  CenterNetOptions options_;
  std::unique_ptr<InferenceEngine> engine_;
  int heat_index_ = 0, wh_index_ = 1;
};

/// Greedy non-maximum suppression within each `cls` (highest score first); returns the kept ones,
/// sorted by score. Also what SensorNode can use for keypoint boxes.
Detections non_max_suppression(Detections detections, double iou_threshold);

}  // namespace edgescene::sensor
