#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <map>
#include <random>
#include <vector>

#include "backend/map/ray_bundle.hpp"
#include "backend/map/ray_traversal.hpp"

namespace edgescene::map {
namespace {

// For every voxel of the rays' bounding box: the rays that for_each_crossing reports against the rays
// whose Amanatides–Woo walk visits it. Returns the number of (voxel, ray) pairs found by only one side.
struct Comparison {
  std::size_t pairs = 0, only_walk = 0, only_bundle = 0, voxels_tested = 0;
  std::size_t non_ties = 0;  ///< mismatches where the segment runs through the voxel over a positive length
};

// Length (as a share of the segment) over which the segment from `o` to the centre of `end` runs inside
// voxel v, excluding the end voxel itself: 0 for a segment that only touches a face, edge or corner.
double inside_length(const Eigen::Vector3d& o, const VoxelIndex& end, const VoxelIndex& v) {
  if (v == end) return 0;
  const Eigen::Vector3d d = end.cast<double>() + Eigen::Vector3d::Constant(0.5) - o;
  double t0 = 0, t1 = 1;
  for (int a = 0; a < 3; ++a) {
    const double lo = v[a] - o[a], hi = v[a] + 1 - o[a];
    if (d[a] == 0) {
      if (lo > 0 || hi < 0) return 0;
      continue;
    }
    const double u = lo / d[a], w = hi / d[a];
    t0 = std::max(t0, std::min(u, w));
    t1 = std::min(t1, std::max(u, w));
  }
  return std::max(0.0, t1 - t0);
}
Comparison compare_with_walks(const Eigen::Vector3d& origin, const std::vector<VoxelIndex>& ends) {
  std::map<VoxelKey, std::vector<std::uint32_t>> walked;
  VoxelIndex lo = VoxelIndex::Constant(1 << 20), hi = VoxelIndex::Constant(-(1 << 20));
  for (std::uint32_t i = 0; i < ends.size(); ++i) {
    traverse_voxels(origin, ends[i], [&](std::int32_t x, std::int32_t y, std::int32_t z) {
      walked[pack_key(x, y, z)].push_back(i);
      return true;
    });
    lo = lo.cwiseMin(ends[i]);
    hi = hi.cwiseMax(ends[i]);
  }
  const VoxelIndex o(static_cast<int>(std::floor(origin.x())), static_cast<int>(std::floor(origin.y())),
                     static_cast<int>(std::floor(origin.z())));
  lo = lo.cwiseMin(o) - VoxelIndex::Ones();
  hi = hi.cwiseMax(o) + VoxelIndex::Ones();
  RayBundle bundle;
  EXPECT_TRUE(bundle.build(origin, ends));
  Comparison c;
  for (int x = lo.x(); x <= hi.x(); ++x)
    for (int y = lo.y(); y <= hi.y(); ++y)
      for (int z = lo.z(); z <= hi.z(); ++z) {
        std::vector<std::uint32_t> got;
        bundle.for_each_crossing(VoxelIndex(x, y, z), [&](std::uint32_t i) {
          got.push_back(i);
          return true;
        });
        ++c.voxels_tested;
        std::sort(got.begin(), got.end());
        const auto it = walked.find(pack_key(x, y, z));
        const std::vector<std::uint32_t> want = it == walked.end() ? std::vector<std::uint32_t>{} : it->second;
        std::vector<std::uint32_t> a, b;
        std::set_difference(want.begin(), want.end(), got.begin(), got.end(), std::back_inserter(a));
        std::set_difference(got.begin(), got.end(), want.begin(), want.end(), std::back_inserter(b));
        c.pairs += want.size();
        c.only_walk += a.size();
        c.only_bundle += b.size();
        for (const auto& side : {a, b})
          for (std::uint32_t i : side) c.non_ties += inside_length(origin, ends[i], VoxelIndex(x, y, z)) > 1e-9;
      }
  return c;
}

// Endpoints in a cone of half-angle `half_angle` around `axis`, 2–30 voxels from the origin.
std::vector<VoxelIndex> cone_endpoints(std::mt19937& rng, const Eigen::Vector3d& origin, const Eigen::Vector3d& axis,
                                       double half_angle, int n) {
  std::uniform_real_distribution<double> u(-1, 1), len(2, 30);
  std::vector<VoxelIndex> out;
  while (static_cast<int>(out.size()) < n) {
    const Eigen::Vector3d d = Eigen::Vector3d(u(rng), u(rng), u(rng));
    if (d.norm() > 1 || d.norm() < 1e-3) continue;
    if (std::acos(std::clamp(d.normalized().dot(axis), -1.0, 1.0)) > half_angle) continue;
    const Eigen::Vector3d e = origin + d.normalized() * len(rng);
    const VoxelIndex v(static_cast<int>(std::floor(e.x())), static_cast<int>(std::floor(e.y())),
                       static_cast<int>(std::floor(e.z())));
    if (std::find(out.begin(), out.end(), v) == out.end()) out.push_back(v);  // unique, as integrate casts them
  }
  return out;
}

TEST(RayBundle, CrossingsAreTheVoxelsTheWalksVisit) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  std::size_t pairs = 0, mismatches = 0;
  for (int trial = 0; trial < 4; ++trial) {
    const Eigen::Vector3d origin(100.37 + 7 * u(rng), -20.81 + 7 * u(rng), 26.43 + 3 * u(rng));
    const Eigen::Vector3d axis = Eigen::Vector3d(u(rng), u(rng), -1.5).normalized();  // roughly looking down
    const std::vector<VoxelIndex> ends = cone_endpoints(rng, origin, axis, 0.8, 300);
    const Comparison c = compare_with_walks(origin, ends);
    pairs += c.pairs;
    mismatches += c.only_walk + c.only_bundle;
    EXPECT_EQ(c.only_walk, 0u) << "trial " << trial << ": a walked voxel the crossing test missed";
    EXPECT_EQ(c.only_bundle, 0u) << "trial " << trial << ": a crossing the walk does not visit";
    EXPECT_EQ(c.non_ties, 0u);
  }
  EXPECT_GT(pairs, 4u * 300 * 10);  // the comparison covered thousands of (voxel, ray) pairs
  EXPECT_EQ(mismatches, 0u);
}

TEST(RayBundle, OriginOnVoxelFacesStartsInTheWalksFirstVoxel) {
  // A sensor exactly 2.6 m up at 10 cm voxels sits on a face: the walk starts in floor(origin) and steps
  // out of it at t = 0. Both must agree on that voxel and its neighbours.
  std::mt19937 rng(11);
  const Eigen::Vector3d origin(12.0, -3.0, 26.0);
  const std::vector<VoxelIndex> ends =
      cone_endpoints(rng, origin, Eigen::Vector3d(0.3, 0.2, -1).normalized(), 0.7, 200);
  const Comparison c = compare_with_walks(origin, ends);
  EXPECT_GT(c.pairs, 200u * 10);
  // From a voxel corner to voxel centres, segments pass exactly through edges and corners: there the walk
  // also steps through a voxel the segment only touches (its tie rule picks one of them, x before y before
  // z), while the crossing test counts only positive lengths. Every mismatch must be such a touch.
  EXPECT_GT(c.only_walk, 0u) << "the grid-aligned origin should produce ties";
  EXPECT_EQ(c.non_ties, 0u) << c.only_walk << " only walked, " << c.only_bundle << " only crossed, of " << c.pairs;
}

TEST(RayBundle, StopsWhenTheVisitSaysSoAndRejectsFarVoxels) {
  std::mt19937 rng(3);
  const Eigen::Vector3d origin(0.5, 0.5, 20.5);
  const std::vector<VoxelIndex> ends = cone_endpoints(rng, origin, -Eigen::Vector3d::UnitZ(), 0.6, 100);
  RayBundle bundle;
  ASSERT_TRUE(bundle.build(origin, ends));
  EXPECT_EQ(bundle.size(), ends.size());
  EXPECT_EQ(bundle.origin_voxel(), VoxelIndex(0, 0, 20));
  int calls = 0;
  bundle.for_each_crossing(bundle.origin_voxel(), [&](std::uint32_t) { return ++calls < 3; });
  EXPECT_EQ(calls, 3);
  // Beyond every ray (40 voxels away, rays ≤ 30) and behind the origin: nothing, and no ray is tested.
  EXPECT_EQ(bundle.for_each_crossing(VoxelIndex(0, 0, -25), [](std::uint32_t) { return true; }), 0u);
  std::size_t behind = 0;
  bundle.for_each_crossing(VoxelIndex(0, 0, 25), [&](std::uint32_t) { return ++behind, true; });
  EXPECT_EQ(behind, 0u);
}

TEST(RayBundle, RefusesRaysThatDoNotFitOneProjection) {
  // A panoramic cloud (rays in all directions) cannot be projected centrally: build() says so and the
  // integration walks those rays instead.
  std::mt19937 rng(5);
  std::vector<VoxelIndex> ends = cone_endpoints(rng, {0.5, 0.5, 0.5}, Eigen::Vector3d::UnitZ(), 3.2, 200);
  RayBundle bundle;
  EXPECT_FALSE(bundle.build({0.5, 0.5, 0.5}, ends));
  EXPECT_TRUE(bundle.empty());
  EXPECT_FALSE(bundle.build({0.5, 0.5, 0.5}, std::vector<VoxelIndex>{}));
}

}  // namespace
}  // namespace edgescene::map
