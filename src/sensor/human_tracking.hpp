#pragma once
// Person crops between detector runs and duplicate suppression (docs/reference/original-system.md §3.3, §3.8): human
// NMS on keypoint boxes, and the next frame's crop boxes from this frame's keypoints.
#include <Eigen/Core>
#include <vector>

#include "core/person.hpp"
#include "sensor/detection.hpp"

namespace edgescene::sensor {

struct HumanTrackingOptions {
  double nms_iou = 0.40;  ///< suppress a later (less confident) person above (docs/reference/original-system.md §3.8)
  /// Humans kept / tracked above this mean valid-joint confidence. The original's det_thresh 0.5
  /// (docs/reference/original-system.md §3.1) is on its SimpleBaselines peaks; MoveNet Lightning's peaks on small
  /// people are lower. Measured (vtest.avi, 32 frames, every 25th): real pedestrians score 0.37–0.77, and 0.5 dropped
  /// 30–50 % of them, which left 2–3 persons per frame through the SensorNode.
  double min_person_score = 0.35;
  /// ... and with at least this many valid joints (not in the original, where the score gate did this
  /// job). Measured on the same frames: pedestrians have 9–17 valid joints (5 when half hidden behind
  /// a sign), the detector's false positives at score 0.3 (cones, rocks, a bin) 0–3.
  int min_valid_joints = 5;
  double prev_crop_factor =
      1.25;  ///< keypoint box enlarged ×1.25 (12.5 % per side) (docs/reference/original-system.md §3.3)
};

/// Indices of the persons kept by NMS, in descending score order (score = Person2D::score).
std::vector<int> human_nms(const std::vector<Person2D>& persons, const HumanTrackingOptions& options = {});

/// Detections for the next frame's crops: persons with score above min_person_score and at least one
/// valid non-occluded joint (the keep gate, min_valid_joints included, is applied before: SensorNode); box = keypoint
/// extent of those joints enlarged by prev_crop_factor.
Detections crops_from_keypoints(const std::vector<Person2D>& persons, const HumanTrackingOptions& options = {});

/// Greedy NMS over detections of the same class (score descending), IoU above `iou` suppressed.
Detections nms_detections(Detections dets, double iou);

}  // namespace edgescene::sensor
