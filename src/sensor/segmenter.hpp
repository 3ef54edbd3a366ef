#pragma once
// Semantic segmentation of one sensor frame into the scene taxonomy's C classes.
#include "sensor/class_logits.hpp"
#include "sensor/sensor_frame.hpp"

namespace edgescene::sensor {

class Segmenter {
 public:
  virtual ~Segmenter() = default;
  /// C-class logits aligned with frame.rgb. `detections` are this frame's detections, persons and objects (a composite
  /// segmenter uses them for person and object regions; a pure network ignores them).
  virtual ClassLogits segment(const SensorFrame& frame, const Detections& detections) = 0;
};

}  // namespace edgescene::sensor
