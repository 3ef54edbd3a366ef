#pragma once
// OctoMap (octomap::OcTree::insertPointCloud) fed the same posed clouds as the voxel map: the baseline of
// `bench map`. OctoMap's headers stay in the .cpp.
#include <Eigen/Geometry>
#include <cstddef>
#include <memory>

#include "core/semantic_cloud.hpp"

namespace edgescene::bench {

/// One frame converted once to OctoMap's point cloud (world frame, finite points only) with its sensor
/// origin, so that a timing sees the insertion alone.
class OctoMapCloud {
 public:
  OctoMapCloud(const SemanticCloud& cloud, const Eigen::Isometry3d& T_world_sensor);
  OctoMapCloud(OctoMapCloud&&) noexcept;
  OctoMapCloud& operator=(OctoMapCloud&&) noexcept;
  ~OctoMapCloud();
  std::size_t size() const;  ///< points kept (the finite ones)

 private:
  friend class OctoMapTree;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// An octomap::OcTree at the given resolution (m).
class OctoMapTree {
 public:
  explicit OctoMapTree(double resolution);
  OctoMapTree(OctoMapTree&&) noexcept;
  OctoMapTree& operator=(OctoMapTree&&) noexcept;
  ~OctoMapTree();
  /// insertPointCloud with free space from the cloud's origin, no range limit, no lazy evaluation;
  /// `discretize` first bins the endpoints into voxels (OctoMap's faster mode, closer to our map's).
  void insert(const OctoMapCloud& cloud, bool discretize);
  std::size_t nodes() const;         ///< OcTree::size()
  std::size_t memory_bytes() const;  ///< OcTree::memoryUsage()

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace edgescene::bench
