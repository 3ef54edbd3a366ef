#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>
#include <tuple>

#include "backend/map/occupancy_filter.hpp"
#include "backend/map/ray_traversal.hpp"

namespace edgescene::map {
namespace {

TEST(RayTraversal, VisitsExactlyTheVoxelsTheSegmentCrosses) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(-20, 20);
  int checked = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Eigen::Vector3d from(u(rng), u(rng), u(rng) * 0.3);
    const Eigen::Vector3i to(static_cast<int>(std::floor(u(rng))), static_cast<int>(std::floor(u(rng))),
                             static_cast<int>(std::floor(u(rng) * 0.3)));
    std::vector<Eigen::Vector3i> visited;
    const int n = traverse_voxels(from, to, [&](int x, int y, int z) {
      visited.emplace_back(x, y, z);
      return true;
    });
    const Eigen::Vector3i start(static_cast<int>(std::floor(from.x())), static_cast<int>(std::floor(from.y())),
                                static_cast<int>(std::floor(from.z())));
    ASSERT_EQ(n, (to - start).cwiseAbs().sum());
    ASSERT_EQ(static_cast<int>(visited.size()), n);
    if (n == 0) continue;
    EXPECT_EQ(visited.front(), start);
    // 6-connected, ending next to the target voxel.
    for (std::size_t i = 1; i < visited.size(); ++i) ASSERT_EQ((visited[i] - visited[i - 1]).cwiseAbs().sum(), 1);
    EXPECT_EQ((to - visited.back()).cwiseAbs().sum(), 1);
    // Dense sampling of the segment from `from` to the target's centre: every sampled voxel before the
    // target must be in the visited set (no voxel skipped).
    std::set<std::tuple<int, int, int>> vs;
    for (const auto& v : visited) vs.insert({v.x(), v.y(), v.z()});
    const Eigen::Vector3d end = to.cast<double>() + Eigen::Vector3d::Constant(0.5);
    const int samples = 20000;
    int missing = 0;
    for (int k = 0; k <= samples; ++k) {
      const Eigen::Vector3d p = from + (end - from) * (double(k) / samples);
      const Eigen::Vector3i v(static_cast<int>(std::floor(p.x())), static_cast<int>(std::floor(p.y())),
                              static_cast<int>(std::floor(p.z())));
      if (v == to) break;
      missing += vs.count({v.x(), v.y(), v.z()}) == 0;
    }
    EXPECT_EQ(missing, 0) << "trial " << trial;
    ++checked;
  }
  EXPECT_GT(checked, 250);
}

TEST(RayTraversal, AxisAlignedAndStop) {
  int n = traverse_voxels(Eigen::Vector3d(0.5, 0.5, 0.5), Eigen::Vector3i(10, 0, 0), [](int, int y, int z) {
    EXPECT_EQ(y, 0);
    EXPECT_EQ(z, 0);
    return true;
  });
  EXPECT_EQ(n, 10);
  int seen = 0;
  n = traverse_voxels(Eigen::Vector3d(0.5, 0.5, 0.5), Eigen::Vector3i(0, -10, 0),
                      [&](int, int, int) { return ++seen < 3; });
  EXPECT_EQ(n, 3);
  EXPECT_EQ(
      traverse_voxels(Eigen::Vector3d(2.2, 3.3, 4.4), Eigen::Vector3i(2, 3, 4), [](int, int, int) { return true; }), 0);
}

}  // namespace
}  // namespace edgescene::map

namespace edgescene::map {
namespace {

TEST(RayTraversal, SkippingEmptyBlocksVisitsTheSameStoredVoxels) {
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> u(-40, 40);
  std::uniform_int_distribution<int> cell(-40, 40);
  int rays = 0, differing = 0;
  long covered = 0, visited_skip = 0, visited_full = 0;
  for (int trial = 0; trial < 50; ++trial) {
    OccupancyFilter f;
    for (int i = 0; i < 30 + trial * 5; ++i) f.set(cell(rng), cell(rng), cell(rng) / 4);
    for (int r = 0; r < 40; ++r) {
      const Eigen::Vector3d from(u(rng), u(rng), u(rng) * 0.25);
      const Eigen::Vector3i to(cell(rng), cell(rng), cell(rng) / 4);
      std::vector<Eigen::Vector3i> want, got;
      const int n = traverse_voxels(from, to, [&](int x, int y, int z) {
        ++visited_full;
        if (f.maybe(x, y, z)) want.emplace_back(x, y, z);
        return true;
      });
      const int m = traverse_skipping<OccupancyFilter::kBlockShift>(
          from, to, [&](int bx, int by, int bz) { return f.block_empty(bx, by, bz); },
          [&](int x, int y, int z) {
            ++visited_skip;
            if (f.maybe(x, y, z)) got.emplace_back(x, y, z);
            return true;
          });
      ASSERT_EQ(m, n);
      ++rays;
      covered += n;
      differing += got != want;
    }
  }
  EXPECT_LE(differing, rays / 100) << differing << " of " << rays;  // only FP ties after a jump
  EXPECT_LT(visited_skip, visited_full / 2);                        // most of the walk crosses empty blocks
  EXPECT_GT(covered, 50000);
}

// A hall-like set of stored voxels and its filter: a floor slab, a wall, and furniture boxes at assorted
// heights, spread over more than the filter's wraps so that aliased tiles and levels occur.
struct Stored {
  OccupancyFilter filter;
  std::set<std::tuple<int, int, int>> voxels;
  void set(int x, int y, int z) {
    filter.set(x, y, z);
    voxels.emplace(x, y, z);
  }
  bool contains(int x, int y, int z) const { return voxels.count({x, y, z}) > 0; }
};

Stored furnished_voxels(std::mt19937& rng) {
  Stored f;
  for (int x = -60; x < 200; ++x)
    for (int y = -40; y < 120; ++y) f.set(x, y, -1);  // floor
  for (int y = -40; y < 120; ++y)
    for (int z = 0; z < 30; ++z) f.set(-61, y, z);  // wall
  std::uniform_int_distribution<int> px(-50, 190), py(-30, 110), pz(0, 22), size(1, 8);
  for (int b = 0; b < 60; ++b) {
    const int x0 = px(rng), y0 = py(rng), z0 = pz(rng), sx = size(rng), sy = size(rng), sz = size(rng);
    for (int x = x0; x < x0 + sx; ++x)
      for (int y = y0; y < y0 + sy; ++y)
        for (int z = z0; z < z0 + sz; ++z) f.set(x, y, z);
  }
  return f;
}

TEST(RayTraversal, TileJumpsVisitTheStoredVoxelsOfTheFullWalk) {
  std::mt19937 rng(29);
  std::uniform_real_distribution<double> ux(-55, 195), uy(-35, 115), uz(0.2, 28);
  std::uniform_real_distribution<double> unit(0, 1);
  long rays = 0, covered = 0, visited_jump = 0, visited_plain = 0, same_as_accumulated = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const Stored f = furnished_voxels(rng);
    for (int r = 0; r < 100; ++r) {
      // Cameras high up, targets anywhere (rays descending and climbing, short and long); every 10th
      // ray axis-aligned or on a diagonal through voxel corners, where boundary ties happen.
      Eigen::Vector3d from(ux(rng), uy(rng), uz(rng));
      Eigen::Vector3i to(static_cast<int>(std::floor(ux(rng))), static_cast<int>(std::floor(uy(rng))),
                         static_cast<int>(std::floor(uz(rng))));
      if (r % 10 == 0) from = to.cast<double>() + Eigen::Vector3d(0.5 + 20 * (unit(rng) < 0.5), 0.5 + 17, 0.5);
      if (r % 10 == 1) from = to.cast<double>() + Eigen::Vector3d(13.5, 0.5, 0.5);
      std::vector<Eigen::Vector3i> plain, jumped, accumulated;
      auto record = [&](std::vector<Eigen::Vector3i>& out, long& count) {
        return [&out, &count, &f](int x, int y, int z) {
          ++count;
          if (f.contains(x, y, z)) out.emplace_back(x, y, z);
          return true;
        };
      };
      long dummy = 0;
      const int n_plain = traverse_tiles<OccupancyFilter::kTileShift>(
          from, to, [](int, int, int, int) { return false; }, record(plain, visited_plain));
      const int n_jump = traverse_tiles<OccupancyFilter::kTileShift>(
          from, to, [&](int tx, int ty, int lo, int hi) { return f.filter.tile_empty(tx, ty, lo, hi); },
          record(jumped, visited_jump));
      const int n_acc = traverse_voxels(from, to, record(accumulated, dummy));
      ASSERT_EQ(n_jump, n_plain);
      ASSERT_EQ(n_plain, n_acc);
      // Exact: the jumps only leave out voxels where nothing is stored.
      ASSERT_EQ(jumped, plain) << "ray " << r << " of trial " << trial;
      same_as_accumulated += plain == accumulated;
      ++rays;
      covered += n_plain;
    }
  }
  // Direct and summed face parameters broke the ties of these rays alike (constructed ties included).
  EXPECT_EQ(same_as_accumulated, rays);
  EXPECT_EQ(visited_plain, covered);
  EXPECT_LT(visited_jump, covered / 3) << visited_jump << " of " << covered;  // open space is jumped
  EXPECT_GT(covered, 200000);
}

TEST(RayTraversal, TileJumpsStopWhereTheVisitSaysSo) {
  constexpr int B = 1 << OccupancyFilter::kTileShift;
  OccupancyFilter f;
  f.set(2 * B + 3, 3, 5);  // in the third tile along x
  f.set(2 * B + 4, 3, 5);
  const Eigen::Vector3d from(0.5, 3.5, 5.5);
  int visits = 0;
  const int m = traverse_tiles<OccupancyFilter::kTileShift>(
      from, Eigen::Vector3i(5 * B, 3, 5), [&](int tx, int ty, int lo, int hi) { return f.tile_empty(tx, ty, lo, hi); },
      [&](int x, int y, int z) {
        ++visits;
        return !f.maybe(x, y, z);  // stop at the first stored voxel
      });
  EXPECT_EQ(m, 2 * B + 4);  // voxels 0 … 2B + 3 covered; the walk stopped at the first stored one
  EXPECT_EQ(visits, 4);     // the first two tiles jumped: the third's voxels 2B … 2B + 3 visited
}

}  // namespace
}  // namespace edgescene::map
