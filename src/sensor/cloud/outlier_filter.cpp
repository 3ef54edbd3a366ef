#include "sensor/cloud/outlier_filter.hpp"

#include <array>
#include <cmath>

#include "sensor/cloud/point_kdtree.hpp"

namespace edgescene::sensor::cloud {

std::vector<std::uint32_t> statistical_outlier_inliers(std::span<const Eigen::Vector3f> points,
                                                       const OutlierFilterOptions& o) {
  const std::size_t n = points.size();
  const int k = std::clamp(o.k, 2, 64);
  std::vector<std::uint32_t> keep;
  if (n < static_cast<std::size_t>(k)) {
    for (std::uint32_t i = 0; i < n; ++i) keep.push_back(i);
    return keep;
  }
  PointSpanAdaptor adaptor{points};
  PointKdTree tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  tree.buildIndex();
  std::vector<float> mean_dist(n);
  std::array<std::uint32_t, 64> idx;
  std::array<float, 64> d2;
  double sum = 0, sum2 = 0;
  for (std::size_t i = 0; i < n; ++i) {
    nanoflann::KNNResultSet<float, std::uint32_t> rs(k);
    rs.init(idx.data(), d2.data());
    tree.findNeighbors(rs, points[i].data(), nanoflann::SearchParams(32, 0, false));
    const std::size_t found = rs.size();
    float s = 0;
    int m = 0;
    for (std::size_t j = 0; j < found; ++j)
      if (idx[j] != i) s += std::sqrt(d2[j]), ++m;
    const float md = m ? s / m : 0.f;
    mean_dist[i] = md;
    sum += md;
    sum2 += double(md) * md;
  }
  const double mean = sum / n;
  const double var = std::max(0.0, sum2 / n - mean * mean);
  const double thr = mean + o.std_mul * std::sqrt(var * n / std::max<std::size_t>(1, n - 1));
  keep.reserve(n);
  for (std::uint32_t i = 0; i < n; ++i)
    if (mean_dist[i] <= thr) keep.push_back(i);
  return keep;
}

}  // namespace edgescene::sensor::cloud
