#include <gtest/gtest.h>

#include <limits>

#include "bench/octomap_baseline.hpp"

namespace edgescene::bench {
namespace {

SemanticCloud wall(double x, double step) {
  SemanticCloud c;
  for (double y = -0.5; y <= 0.5 + 1e-9; y += step)
    for (double z = -0.5; z <= 0.5 + 1e-9; z += step) c.push_back_label(Eigen::Vector3f(x, y, z), 1, 0.8f);
  return c;
}

TEST(OctoMapBaseline, KeepsOnlyFinitePoints) {
  SemanticCloud c = wall(2.0, 0.25);  // 5 × 5
  const float nan = std::numeric_limits<float>::quiet_NaN();
  c.push_back_label(Eigen::Vector3f(nan, 0, 0), 1, 0.8f);
  c.push_back_label(Eigen::Vector3f(0, std::numeric_limits<float>::infinity(), 0), 1, 0.8f);
  EXPECT_EQ(OctoMapCloud(c, Eigen::Isometry3d::Identity()).size(), 25u);
}

TEST(OctoMapBaseline, TreeGrowsWithNewSpaceOnly) {
  // Points on voxel centres (OctoMap's 10 cm voxels are centred on 0.05 + 0.1 k): binning them first
  // (discretize) changes nothing, so both modes build the same tree.
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(0.05, 0.05, 0.05);
  const OctoMapCloud near(wall(1.0, 0.1), T), far(wall(2.5, 0.1), T);
  OctoMapTree plain(0.1), disc(0.1);
  EXPECT_EQ(plain.nodes(), 0u);
  plain.insert(near, false);
  disc.insert(near, true);
  const std::size_t n = plain.nodes();
  EXPECT_GT(n, near.size());  // endpoints, the free space in front of them and the inner nodes
  EXPECT_EQ(disc.nodes(), n);
  EXPECT_GT(plain.memory_bytes(), 0u);
  plain.insert(far, false);  // rays through new space
  EXPECT_GT(plain.nodes(), n);
}

}  // namespace
}  // namespace edgescene::bench
