#pragma once
// Person crops between detector runs and duplicate suppression (original.md §3.3, §3.8): human NMS on
// keypoint boxes, and the next frame's crop boxes from this frame's keypoints.
#include <Eigen/Core>
#include <vector>

#include "core/person.hpp"
#include "sensor/detection.hpp"

namespace edgescene::sensor {

struct HumanTrackingOptions {
  double nms_iou = 0.40;            ///< suppress a later (less confident) person above (original.md §3.8)
  double min_person_score = 0.5;    ///< det_thresh: humans kept / tracked above it (original.md §3.1)
  double prev_crop_factor = 1.25;   ///< keypoint box enlarged ×1.25 (12.5 % per side) (original.md §3.3)
};

/// Indices of the persons kept by NMS, in descending score order (score = Person2D::score).
std::vector<int> human_nms(const std::vector<Person2D>& persons, const HumanTrackingOptions& options = {});

/// Detections for the next frame's crops: persons with score above min_person_score and at least one
/// valid non-occluded joint; box = keypoint extent of those joints enlarged by prev_crop_factor.
Detections crops_from_keypoints(const std::vector<Person2D>& persons, const HumanTrackingOptions& options = {});

/// Greedy NMS over detections of the same class (score descending), IoU above `iou` suppressed.
Detections nms_detections(Detections dets, double iou);

}  // namespace edgescene::sensor
