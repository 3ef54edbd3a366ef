#pragma once
// 2.5D keypoints (paper §3.1, docs/reference/original-system.md §3.7): the depth of every joint from a 5×5 window of
// the aligned depth image, a confidence-dependent σ, and the torso consistency heuristic that pulls joints lying on an
// occluder (or on the background) back to the person's torso depth.
#include <vector>

#include "core/image.hpp"
#include "core/person.hpp"

namespace edgescene::sensor {

struct KeypointDepthOptions {
  int window_radius = 2;         ///< px; 5×5 window (docs/reference/original-system.md §3.7 "depth window ±2 px")
  double min_depth = 0.3;        ///< m; validity 300 mm (docs/reference/original-system.md §3.1)
  double max_depth = 10.0;       ///< m; validity 10000 mm (docs/reference/original-system.md §3.1)
  double quantile = 0.33;        ///< depth = 33 % quantile of the window (docs/reference/original-system.md §3.7)
  double ankle_quantile = 0.80;  ///< ankles: 80 % quantile, avoids the floor (docs/reference/original-system.md §3.7)
  double sigma_min = 0.15;       ///< m; logistic σ model min (docs/reference/original-system.md §3.1)
  double sigma_range = 0.60;     ///< m; σ max 0.75 − min 0.15 (docs/reference/original-system.md §3.1)
  double sigma_steepness = 20;   ///< logistic steepness (docs/reference/original-system.md §3.1)
  double sigma_midpoint = 0.65;  ///< logistic midpoint in confidence (docs/reference/original-system.md §3.1)
  double torso_lr_gap =
      0.5;  ///< m; left/right torso sides differ → take the larger (docs/reference/original-system.md §3.7)
  double torso_tb_gap = 0.7;  ///< m; shoulders/hips differ → take the larger (docs/reference/original-system.md §3.7)
  double max_torso_deviation =
      0.75;  ///< m; joints further from the torso depth take it (docs/reference/original-system.md §3.7)
  double deviation_sigma = 0.75;  ///< m; σ of such a replaced joint (docs/reference/original-system.md §3.7)
  /// Persons at or below this get no depth (docs/reference/original-system.md §3.7: det_thresh 0.5, on its network's
  /// peaks); the same MoveNet-measured value as HumanTrackingOptions::min_person_score (see there).
  double min_person_conf = 0.35;
  double overlap_min_iou =
      0.03;  ///< smaller of two persons with IoU in (0.03, 0.40] gets no depth (docs/reference/original-system.md §3.7)
  double overlap_max_iou = 0.40;
};

/// σ of a keypoint depth for joint confidence c in a person of mean confidence c_person (m).
double keypoint_depth_sigma(double c, double c_person, const KeypointDepthOptions& options = {});

/// Depth of one pixel's window: the given quantile of the valid depths, 0 when none is valid.
/// Non-finite, zero and out-of-range values are skipped.
double window_depth(const DepthImage& depth, double u, double v, double quantile,
                    const KeypointDepthOptions& options = {});

/// Fills depth and depth_sigma of the valid, non-occluded COCO joints of one person (0 where the window
/// has no valid depth), then applies the torso heuristic. Joints keep depth 0 when the person has none.
/// Returns the number of joints that got a depth.
/// `scale`: depth-image pixels per colour-image pixel (1 when the depth is aligned at colour size).
int estimate_keypoint_depth(Person2D& person, const DepthImage& depth, const KeypointDepthOptions& options = {},
                            double scale = 1.0);

/// For every person of a frame: which ones should get a depth (confidence, ≥ 1 non-occluded joint, and
/// not the smaller of two overlapping persons).
std::vector<bool> depth_eligible(const std::vector<Person2D>& persons, const KeypointDepthOptions& options = {});

/// Applies estimate_keypoint_depth to the eligible persons; returns the number of joints with depth.
int estimate_keypoint_depths(std::vector<Person2D>& persons, const DepthImage& depth,
                             const KeypointDepthOptions& options = {}, double scale = 1.0);

}  // namespace edgescene::sensor
