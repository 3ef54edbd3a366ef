#include "sensor/cloud/outlier_filter.hpp"

#include <algorithm>
#include <cmath>

namespace edgescene::sensor::cloud {

std::vector<std::uint32_t> statistical_outlier_inliers(std::span<const Eigen::Vector3f> points,
                                                       const OutlierFilterOptions& o, GridKnnStats* knn_stats) {
  const std::size_t n = points.size();
  const int k = std::clamp(o.k, 2, 64);
  std::vector<std::uint32_t> keep;
  if (n < static_cast<std::size_t>(k)) {
    for (std::uint32_t i = 0; i < n; ++i) keep.push_back(i);
    return keep;
  }
  const std::vector<float> mean_dist = knn_mean_distances(points, k - 1, o.grid, knn_stats);
  double sum = 0, sum2 = 0;
  std::size_t m = 0;
  for (const float md : mean_dist)
    if (std::isfinite(md)) sum += md, sum2 += double(md) * md, ++m;
  if (m == 0) return keep;
  const double mean = sum / m;
  const double var = std::max(0.0, sum2 / m - mean * mean);
  const double thr = mean + o.std_mul * std::sqrt(var * m / std::max<std::size_t>(1, m - 1));
  keep.reserve(n);
  for (std::uint32_t i = 0; i < n; ++i)
    if (mean_dist[i] <= thr) keep.push_back(i);
  return keep;
}

}  // namespace edgescene::sensor::cloud
