#pragma once
// Stage 3: statistical outlier removal (docs/reference/original-system.md §3.9): a point whose mean distance to its k −
// 1 nearest other points exceeds mean + α·σ of that statistic over the cloud is removed.
#include <Eigen/Core>
#include <span>
#include <vector>

#include "sensor/cloud/grid_knn.hpp"

namespace edgescene::sensor::cloud {

struct OutlierFilterOptions {
  int k = 10;  ///< neighbours incl. the point itself: the mean over 9 others (docs/reference/original-system.md §3.9)
  double std_mul = 0.5;  ///< threshold mean + 0.5·σ (docs/reference/original-system.md §3.9)
  /// The exact grid kNN (the original used a KD-tree; same result, see grid_knn.hpp). The semantic
  /// cloud builder sets grid.cell to its voxel size.
  GridKnnOptions grid;
};

/// Indices of the points kept, ascending. Fewer than k points: all are kept. Non-finite points are
/// removed and do not enter the statistic.
std::vector<std::uint32_t> statistical_outlier_inliers(std::span<const Eigen::Vector3f> points,
                                                       const OutlierFilterOptions& options = {},
                                                       GridKnnStats* knn_stats = nullptr);

}  // namespace edgescene::sensor::cloud
