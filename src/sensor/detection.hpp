#pragma once
// A 2D detection as the sensor's detectors (CenterNet on RGB, the thermal blob detector, feedback
// re-adds) produce it, already mapped to the scene taxonomy.
#include <Eigen/Core>
#include <algorithm>
#include <vector>

namespace edgescene::sensor {

enum class DetectionSource { kRgb, kThermal, kKeypoints, kFeedback };

struct Detection {
  Eigen::Vector4d box = Eigen::Vector4d::Zero();  ///< x0 y0 x1 y1, colour-image pixels
  double score = 0;                               ///< 0..1
  int cls = -1;         ///< semantic class (core/semantic_classes.hpp), person = semantic::kPerson
  int coco_class = -1;  ///< detector's own class id when it has one (COCO-80), else −1
  DetectionSource source = DetectionSource::kRgb;
};

using Detections = std::vector<Detection>;

/// Intersection over union of two x0 y0 x1 y1 boxes (0 when either is empty).
inline double iou(const Eigen::Vector4d& a, const Eigen::Vector4d& b) {
  const double ix = std::max(0.0, std::min(a[2], b[2]) - std::max(a[0], b[0]));
  const double iy = std::max(0.0, std::min(a[3], b[3]) - std::max(a[1], b[1]));
  const double inter = ix * iy;
  const double ua = std::max(0.0, a[2] - a[0]) * std::max(0.0, a[3] - a[1]) +
                    std::max(0.0, b[2] - b[0]) * std::max(0.0, b[3] - b[1]) - inter;
  return ua > 0 ? inter / ua : 0.0;
}

}  // namespace edgescene::sensor
