#include "sensor/cloud/euclidean_cluster.hpp"

#include <algorithm>

#include "sensor/cloud/point_kdtree.hpp"

namespace edgescene::sensor::cloud {

double ClusterTolerance::at(double range) const { return std::max(min_tolerance, rad_per_px * range) * factor; }

std::vector<std::uint32_t> grow_cluster(std::span<const Eigen::Vector3f> points, std::uint32_t seed,
                                        const ClusterTolerance& tol) {
  std::vector<std::uint32_t> out;
  if (seed >= points.size()) return out;
  PointSpanAdaptor adaptor{points};
  PointKdTree tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  tree.buildIndex();
  std::vector<char> in(points.size(), 0);
  std::vector<std::uint32_t> frontier{seed};
  in[seed] = 1;
  std::vector<std::pair<std::uint32_t, float>> hits;
  nanoflann::SearchParams params(32, 0, false);
  while (!frontier.empty()) {
    const std::uint32_t i = frontier.back();
    frontier.pop_back();
    out.push_back(i);
    const double r = tol.at(points[i].norm());
    hits.clear();
    tree.radiusSearch(points[i].data(), static_cast<float>(r * r), hits, params);
    for (const auto& [j, d2] : hits)
      if (!in[j]) in[j] = 1, frontier.push_back(j);
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace edgescene::sensor::cloud
