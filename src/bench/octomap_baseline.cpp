#include "bench/octomap_baseline.hpp"

#include <octomap/OcTree.h>

namespace edgescene::bench {

struct OctoMapCloud::Impl {
  octomap::Pointcloud points;
  octomap::point3d origin;
};

OctoMapCloud::OctoMapCloud(const SemanticCloud& cloud, const Eigen::Isometry3d& T) : impl_(std::make_unique<Impl>()) {
  impl_->points.reserve(cloud.size());
  for (const auto& p : cloud.points) {
    if (!p.allFinite()) continue;
    const Eigen::Vector3d w = T * p.cast<double>();
    impl_->points.push_back(static_cast<float>(w.x()), static_cast<float>(w.y()), static_cast<float>(w.z()));
  }
  const Eigen::Vector3d o = T.translation();
  impl_->origin = octomap::point3d(o.x(), o.y(), o.z());
}
OctoMapCloud::OctoMapCloud(OctoMapCloud&&) noexcept = default;
OctoMapCloud& OctoMapCloud::operator=(OctoMapCloud&&) noexcept = default;
OctoMapCloud::~OctoMapCloud() = default;
std::size_t OctoMapCloud::size() const { return impl_->points.size(); }

struct OctoMapTree::Impl {
  explicit Impl(double resolution) : tree(resolution) {}
  octomap::OcTree tree;
};

OctoMapTree::OctoMapTree(double resolution) : impl_(std::make_unique<Impl>(resolution)) {}
OctoMapTree::OctoMapTree(OctoMapTree&&) noexcept = default;
OctoMapTree& OctoMapTree::operator=(OctoMapTree&&) noexcept = default;
OctoMapTree::~OctoMapTree() = default;

void OctoMapTree::insert(const OctoMapCloud& cloud, bool discretize) {
  impl_->tree.insertPointCloud(cloud.impl_->points, cloud.impl_->origin, -1, false, discretize);
}
std::size_t OctoMapTree::nodes() const { return impl_->tree.size(); }
std::size_t OctoMapTree::memory_bytes() const { return impl_->tree.memoryUsage(); }

}  // namespace edgescene::bench
