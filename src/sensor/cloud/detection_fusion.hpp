#pragma once
// Stage 6: detection boxes refine the per-point class distributions (docs/reference/original-system.md §3.9 step 6).
// Each point takes one box; inside a box, the cluster grown from a seed near the front of the object
// fuses the box's maximum-entropy distribution (w_det on the box class, the rest spread evenly) by
// Bayes' rule in log form; points of the box's class outside the cluster are reset to uniform
// (segmentation "bleeding" removed).
#include <Eigen/Core>
#include <span>
#include <vector>

#include "sensor/detection.hpp"

namespace edgescene::sensor::cloud {

struct DetectionFusionOptions {
  double seed_quantile =
      0.25;  ///< seed = the 25 % range quantile of the box's points (docs/reference/original-system.md §3.9)
  double agree_fraction =
      0.2;  ///< seed among agreeing points when they exceed 20 % (docs/reference/original-system.md §3.9)
  double contain_fraction =
      0.5;  ///< a smaller box inside the candidate replaces it above 50 % (docs/reference/original-system.md §3.9)
  double thermal_sigma = 0.75;  ///< thermal boxes: σ = 0.75 × size (docs/reference/original-system.md §3.9)
  double min_tolerance = 0.05;  ///< m; cluster tolerance floor (docs/reference/original-system.md §3.9)
  double person_factor = 2.5;   ///< cluster tolerance factor for persons (docs/reference/original-system.md §3.9)
  double object_factor = 1.5;   ///< … and for objects (docs/reference/original-system.md §3.9)
  /// Threads (1: one; ≤ 0: the hardware's count): the point-to-box pass runs in bands of points and the
  /// boxes' clusters on separate threads. Every point belongs to one box, so the results are the
  /// single-threaded ones for every value.
  int threads = 1;
};

struct DetectionFusionInput {
  std::span<const Eigen::Vector3f> points;  ///< sensor frame
  std::span<const Eigen::Vector2f> pixels;  ///< colour-image pixel of each point
  std::span<const int> seg_argmax;          ///< segmentation class of each point (−1 = none)
  std::span<const char> fixed;              ///< non-zero: skip (floor points)
  double rad_per_px = 0.0021;               ///< angular pixel size (1/fy)
  int person_class = 10;                    ///< semantic::kPerson
};

struct DetectionFusionStats {
  std::size_t fused = 0;    ///< points whose distribution took a box's evidence
  std::size_t cleared = 0;  ///< points of a box's class outside its cluster, reset to uniform
};

/// probs: points.size() × num_classes probabilities, updated in place.
DetectionFusionStats fuse_detections(const DetectionFusionInput& in, const Detections& detections, int num_classes,
                                     std::span<float> probs, const DetectionFusionOptions& options = {});

}  // namespace edgescene::sensor::cloud
