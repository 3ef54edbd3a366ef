#pragma once
// Stage 3: statistical outlier removal (original.md §3.9): a point whose mean distance to its k − 1
// nearest other points exceeds mean + α·σ of that statistic over the cloud is removed.
#include <Eigen/Core>
#include <span>
#include <vector>

namespace edgescene::sensor::cloud {

struct OutlierFilterOptions {
  int k = 10;            ///< neighbours incl. the point itself: the mean over 9 others (original.md §3.9)
  double std_mul = 0.5;  ///< threshold mean + 0.5·σ (original.md §3.9)
};

/// Indices of the points kept, ascending. nanoflann KD-tree (as the original). Fewer than k points:
/// all are kept.
std::vector<std::uint32_t> statistical_outlier_inliers(std::span<const Eigen::Vector3f> points,
                                                       const OutlierFilterOptions& options = {});

}  // namespace edgescene::sensor::cloud
