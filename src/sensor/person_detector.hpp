#pragma once
// A detector of persons and objects on one sensor image (CenterNet on RGB, blobs on thermal, …).
#include "core/image.hpp"
#include "sensor/detection.hpp"

namespace edgescene::sensor {

class PersonDetector {
 public:
  virtual ~PersonDetector() = default;
  /// Persons and (when the detector has them) indoor objects, classes mapped to the scene taxonomy,
  /// after score threshold and NMS. Throws std::invalid_argument on an empty or malformed image.
  virtual Detections detect(const ImageU8& image) = 0;
};

}  // namespace edgescene::sensor
