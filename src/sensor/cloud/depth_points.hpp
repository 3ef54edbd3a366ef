#pragma once
// Stage 1 of the semantic cloud chain: depth image → 3D points in the camera (= sensor) frame.
#include <Eigen/Core>
#include <vector>

#include "core/image.hpp"

namespace edgescene::sensor::cloud {

struct DepthPointsOptions {
  double min_depth = 0.3;   ///< m; docs/reference/original-system.md §3.9 keeps depth in (300, 12000) mm
  double max_depth = 12.0;  ///< m; docs/reference/original-system.md §3.9
  /// Threads (1: one; ≤ 0: the hardware's count), each back-projecting a band of rows; the points and
  /// their order are the single-threaded ones for every value.
  int threads = 1;
};

struct DepthPoints {
  std::vector<Eigen::Vector3f> points;
  std::size_t invalid = 0;  ///< pixels skipped: zero, non-finite or out of range
};

/// Back-projects every valid pixel with the pinhole K (fx, fy, cx, cy of the depth image; negative fy
/// allowed, as in ICL-NUIM). Distortion is ignored: depth images are rectified.
DepthPoints depth_to_points(const DepthImage& depth, const Eigen::Matrix3d& K, const DepthPointsOptions& options = {});

}  // namespace edgescene::sensor::cloud
