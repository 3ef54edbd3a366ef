#include <gtest/gtest.h>

#include <random>

#include "backend/map/occlusion_query.hpp"

namespace edgescene::map {
namespace {

// A wall in the plane x ∈ [3.0, 3.0 + 0.1·thickness), y ∈ [−2, 2], z ∈ [0, 2.5].
VoxelMap wall_map(int thickness) {
  VoxelMap m;
  for (int t = 0; t < thickness; ++t)
    for (int y = -20; y < 20; ++y)
      for (int z = 0; z < 25; ++z) m.hit(m.find_or_insert({30 + t, y, z}));
  return m;
}

const Eigen::Vector3d kCam(0.0, 0.03, 1.52);

TEST(Occlusion, BehindAWallOfTwoVoxels) {
  const VoxelMap m = wall_map(2);
  EXPECT_TRUE(occluded(m, kCam, {4.5, 0.3, 1.0}));
  EXPECT_TRUE(occluded(m, kCam, {5.0, -1.0, 0.3}));
  // In front of the wall, and beside it in open space.
  EXPECT_FALSE(occluded(m, kCam, {2.5, 0.3, 1.0}));
  EXPECT_FALSE(occluded(m, kCam, {4.5, 4.0, 1.0}));  // the ray passes beside the wall (y > 2)
  // A joint touching the wall's front face: its own surroundings are ignored.
  EXPECT_FALSE(occluded(m, kCam, {2.93, 0.3, 1.0}));
  // A wall of one voxel crossed head-on meets only one occupied voxel: k = 2 is not reached.
  const VoxelMap thin = wall_map(1);
  EXPECT_FALSE(occluded(thin, {0.05, 0.05, 1.05}, {5.05, 0.05, 1.05}));
  OcclusionOptions k1;
  k1.min_occupied = 1;
  EXPECT_TRUE(occluded(thin, {0.05, 0.05, 1.05}, {5.05, 0.05, 1.05}, k1));
  // An empty map never occludes.
  EXPECT_FALSE(occluded(VoxelMap{}, kCam, {4.5, 0.3, 1.0}));
}

TEST(Occlusion, VoxelsNextToTheCameraAreIgnored) {
  // The wall 0.5 m from the camera is within the ignored first metre (the camera's own mount).
  VoxelMap m;
  for (int t = 0; t < 3; ++t)
    for (int y = -5; y < 5; ++y)
      for (int z = 10; z < 20; ++z) m.hit(m.find_or_insert({5 + t, y, z}));
  EXPECT_FALSE(occluded(m, kCam, {3.0, 0.0, 1.5}));
  OcclusionOptions none;
  none.ignore_near_camera = 0;
  EXPECT_TRUE(occluded(m, kCam, {3.0, 0.0, 1.5}, none));
}

TEST(Occlusion, BatchAndAdapterAgreeWithSingleQueries) {
  const VoxelMap m = wall_map(3);
  const std::vector<Eigen::Vector3d> cams = {kCam, {6.0, 0.0, 1.5}, {3.1, 5.0, 1.5}};
  const std::vector<Eigen::Vector3d> joints = {{4.5, 0.3, 1.0}, {2.0, 0.0, 1.0}, {3.1, -3.0, 1.2}, {8, 0, 1}};
  const auto batch = occluded_batch(m, cams, joints);
  ASSERT_EQ(batch.size(), cams.size() * joints.size());
  const auto query = make_occlusion_query(m);
  int occluded_count = 0;
  for (std::size_t c = 0; c < cams.size(); ++c)
    for (std::size_t j = 0; j < joints.size(); ++j) {
      const bool single = occluded(m, cams[c], joints[j]);
      EXPECT_EQ(batch[c * joints.size() + j] != 0, single) << c << " " << j;
      EXPECT_EQ(query(cams[c], joints[j]), single);
      occluded_count += single;
    }
  // cam 0 sees joint 0 and 3 behind the wall; cam 1 (behind the wall) sees joint 1 through it.
  EXPECT_TRUE(batch[0 * 4 + 0]);
  EXPECT_TRUE(batch[0 * 4 + 3]);
  EXPECT_FALSE(batch[0 * 4 + 1]);
  EXPECT_TRUE(batch[1 * 4 + 1]);
  EXPECT_FALSE(batch[1 * 4 + 0]);
  EXPECT_GE(occluded_count, 4);
}

TEST(Occlusion, TileJumpsGiveTheFlagsOfTheWalkOverEveryVoxel) {
  // A 12 × 22 m hall: floor, ceiling, walls, and boxes of furniture at assorted heights; cameras under the
  // ceiling by the walls, joints anywhere at body height.
  VoxelMap m;
  for (int x = 0; x < 120; ++x)
    for (int y = 0; y < 220; ++y) m.hit(m.find_or_insert({x, y, 0})), m.hit(m.find_or_insert({x, y, 40}));
  for (int z = 0; z < 40; ++z) {
    for (int y = 0; y < 220; ++y) m.hit(m.find_or_insert({-1, y, z})), m.hit(m.find_or_insert({120, y, z}));
    for (int x = 0; x < 120; ++x) m.hit(m.find_or_insert({x, -1, z})), m.hit(m.find_or_insert({x, 220, z}));
  }
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> bx(0, 110), by(0, 210), bz(1, 15), bs(2, 9);
  for (int b = 0; b < 80; ++b) {
    const int x0 = bx(rng), y0 = by(rng), z0 = bz(rng), sx = bs(rng), sy = bs(rng), sz = bs(rng);
    for (int x = x0; x < x0 + sx; ++x)
      for (int y = y0; y < y0 + sy; ++y)
        for (int z = z0; z < z0 + sz; ++z) m.hit(m.find_or_insert({x, y, z}));
  }
  std::uniform_real_distribution<double> ux(0.3, 11.7), uy(0.3, 21.7), uz(0.1, 1.8), side(0, 1);
  OcclusionOptions every;
  every.jump_tiles = false;
  int queries = 0, differ = 0, hidden = 0;
  for (int q = 0; q < 4000; ++q) {
    const Eigen::Vector3d cam =
        side(rng) < 0.5 ? Eigen::Vector3d(0.23, uy(rng), 3.57) : Eigen::Vector3d(ux(rng), 21.77, 3.61);
    const Eigen::Vector3d joint(ux(rng), uy(rng), uz(rng));
    const bool a = occluded(m, cam, joint), b = occluded(m, cam, joint, every);
    ++queries;
    differ += a != b;
    hidden += b;
  }
  EXPECT_EQ(differ, 0) << differ << " of " << queries;
  // Both outcomes are common, so the agreement says something.
  EXPECT_GT(hidden, queries / 20);
  EXPECT_LT(hidden, queries * 19 / 20);
}

}  // namespace
}  // namespace edgescene::map
