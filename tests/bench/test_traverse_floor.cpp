#include <gtest/gtest.h>

#include <cstdlib>

#include "backend/map/integrate.hpp"
#include "backend/map/map_test_util.hpp"
#include "bench/traverse_floor.hpp"

namespace edgescene::bench {
namespace {

// Amanatides–Woo walks are 6-connected: from the origin's voxel (included) to the end voxel (excluded,
// it is the hit) they visit exactly |Δx| + |Δy| + |Δz| voxels.
TEST(TraverseFloor, VisitsTheManhattanLengthOfEveryWalk) {
  const double res = 0.1;
  const Eigen::Vector3d origin(0.03, 0.07, 1.02);  // voxel (0, 0, 10)
  const std::vector<map::VoxelIndex> ends = {{5, 0, 10}, {-7, 3, 2}, {0, 0, 10}, {12, -9, 0}, {1, 30, 25}};
  std::size_t expected = 0;
  for (const auto& e : ends) expected += std::abs(e.x()) + std::abs(e.y()) + std::abs(e.z() - 10);
  std::uint64_t checksum = 0;
  EXPECT_EQ(traverse_floor(origin, res, ends, &checksum), expected);
  EXPECT_EQ(traverse_floor(origin, res, {}, &checksum), 0u);
  EXPECT_EQ(checksum, 0u);
}

TEST(TraverseFloor, ChecksumDependsOnTheVisitedVoxels) {
  const std::vector<map::VoxelIndex> ends = {{20, 4, 0}, {-3, 15, 1}};
  std::uint64_t a = 0, b = 0, c = 0;
  traverse_floor({0.05, 0.05, 1.05}, 0.1, ends, &a);
  traverse_floor({0.05, 0.05, 1.05}, 0.1, ends, &b);
  traverse_floor({0.35, 0.05, 1.05}, 0.1, ends, &c);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  EXPECT_GT(traverse_floor({0.05, 0.05, 1.05}, 0.1, ends, nullptr), 0u);  // no checksum asked for
}

// The floor walks exactly what the map's full traversal walks (its `visits`), without the map.
TEST(TraverseFloor, WalksWhatTheFullTraversalWalks) {
  SemanticCloud cloud;
  map::test::add_x_plane(cloud, map::test::kSensor, 3.0, -1.0, 1.0, 0.0, 2.0, semantic::kWall);
  map::test::add_box(cloud, map::test::kSensor, {1.0, -0.3, 0.0}, {1.4, 0.3, 0.7}, semantic::kTable);
  map::IntegrateOptions o;
  o.free_space.method = map::FreeSpaceOptions::Method::kWalks;
  o.free_space.shared_prefixes = false;
  map::Integrator integ(o);
  map::VoxelMap m;
  integ.integrate(m, cloud, map::test::kSensor);  // the first frame builds the map
  const map::IntegrationStats st = integ.integrate(m, cloud, map::test::kSensor);
  const auto ends = map::unique_endpoints(cloud, map::test::kSensor, m.resolution());
  ASSERT_GT(ends.size(), 100u);
  EXPECT_EQ(ends.size(), st.endpoints);
  EXPECT_EQ(traverse_floor(map::test::kSensor.translation(), m.resolution(), ends, nullptr), st.visits);
}

}  // namespace
}  // namespace edgescene::bench
