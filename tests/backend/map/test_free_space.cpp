// Free space during integration: moved objects disappear, prior voxels and grazing surfaces survive,
// and the crossing tests, the walks with shared prefixes and the full traversal agree.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "backend/map/integrate.hpp"
#include "map_test_util.hpp"

namespace edgescene::map {
namespace {

using test::add_box;
using test::add_x_plane;
using test::count_class_in;
using test::kSensor;
using test::same_map;
using namespace semantic;

TEST(Integrate, MovedChairDisappearsFromAAndAppearsAtB) {
  for (const auto method : {FreeSpaceOptions::Method::kCrossings, FreeSpaceOptions::Method::kWalks}) {
    SCOPED_TRACE(method == FreeSpaceOptions::Method::kWalks ? "walks" : "crossings");
    IntegrateOptions o;
    o.free_space.method = method;
    VoxelMap m;
    // Chair surfaces (a solid block of points at 5 cm, offset into the voxel interiors), on a floor in
    // front of a wall. When the chair moves from A to B, the floor under A and the wall behind it become
    // visible and their rays cross A.
    const Eigen::Vector3d a_lo(2.025, -0.175, 0.075), a_hi(2.375, 0.175, 0.425);
    const Eigen::Vector3d b_lo(2.025, 1.025, 0.075), b_hi(2.375, 1.375, 0.425);
    SemanticCloud at_a, at_b;
    for (SemanticCloud* c : {&at_a, &at_b}) {
      add_x_plane(*c, kSensor, 4.025, -0.975, 1.975, 0.025, 1.475, kWall);
      const Eigen::Isometry3d Tsw = kSensor.inverse();
      for (double x = 0.825; x < 4.0; x += 0.05)
        for (double y = -0.975; y < 2.0; y += 0.05) {
          const bool under_a = x > 2.0 && x < 2.4 && y > -0.2 && y < 0.2;
          const bool under_b = x > 2.0 && x < 2.4 && y > 1.0 && y < 1.4;
          if ((c == &at_a && under_a) || (c == &at_b && under_b)) continue;
          c->push_back_label((Tsw * Eigen::Vector3d(x, y, 0.025)).cast<float>(), kFloor, 0.8f);
        }
    }
    add_box(at_a, kSensor, a_lo, a_hi, kChair);
    add_box(at_b, kSensor, b_lo, b_hi, kChair);
    for (int i = 0; i < 5; ++i) integrate(m, at_a, kSensor, o);
    const Eigen::Vector3d pad(0.05, 0.05, 0.05);
    const int chair_a = count_class_in(m, a_lo - pad, a_hi + pad, kChair);
    EXPECT_EQ(chair_a, 4 * 4 * 5);  // the block covers 4 × 4 × 5 voxels
    int updates_to_clear = -1;
    std::size_t freed = 0;
    for (int i = 1; i <= 10 && updates_to_clear < 0; ++i) {
      freed += integrate(m, at_b, kSensor, o).freed;
      if (count_class_in(m, a_lo - pad, a_hi + pad, kChair) == 0) updates_to_clear = i;
    }
    for (VoxelMap::Slot s = 0; s < m.size(); ++s) {
      const Eigen::Vector3d c = m.center_of(m.index(s));
      if ((c.array() >= (a_lo - pad).array()).all() && (c.array() <= (a_hi + pad).array()).all() &&
          m.best_class(s).cls == kChair)
        ADD_FAILURE() << "chair voxel left at " << m.index(s).transpose() << ", log-odds " << m.occupancy_log_odds(s);
    }
    // Saturated at +1.2 log-odds and −0.4 per miss: three updates clear a voxel (the target: gone within ≤ 3 map
    // updates).
    EXPECT_GE(updates_to_clear, 1);
    EXPECT_LE(updates_to_clear, 3);
    EXPECT_GE(freed, static_cast<std::size_t>(chair_a) / 2);  // most were erased, the rest relabelled floor
    EXPECT_EQ(count_class_in(m, b_lo - pad, b_hi + pad, kChair), chair_a);
  }
}

TEST(Integrate, PriorWallSurvivesFreeSpaceRays) {
  for (const auto method : {FreeSpaceOptions::Method::kCrossings, FreeSpaceOptions::Method::kWalks}) {
    SCOPED_TRACE(method == FreeSpaceOptions::Method::kWalks ? "walks" : "crossings");
    IntegrateOptions o;
    o.free_space.method = method;
    VoxelMap m;
    // A prior wall at x = 2 (one voxel thick), then observations of a wall behind it at x = 4 whose rays
    // pass straight through the prior voxels.
    for (int y = -5; y <= 5; ++y)
      for (int z = 0; z <= 10; ++z) {
        const auto s = m.find_or_insert({20, y, z});
        m.state(s).flags |= VoxelState::kPrior;
        m.hit(s);
      }
    const std::size_t prior = m.size();
    SemanticCloud c;
    add_x_plane(c, kSensor, 4.0, -1.2, 1.2, -1.2, 1.4, kWall);  // its rays cover the whole prior wall
    std::size_t visits = 0;
    for (int i = 0; i < 20; ++i) visits += integrate(m, c, kSensor, o).visits;
    if (method == FreeSpaceOptions::Method::kWalks) {
      EXPECT_GT(visits, 20u * 100);
    }
    int kept = 0;
    for (int y = -5; y <= 5; ++y)
      for (int z = 0; z <= 10; ++z) kept += m.occupied(VoxelIndex(20, y, z));
    EXPECT_EQ(kept, static_cast<int>(prior));
    // The same wall without the prior flag is cleared.
    VoxelMap m2;
    for (int y = -5; y <= 5; ++y)
      for (int z = 0; z <= 10; ++z) m2.hit(m2.find_or_insert({20, y, z}));
    for (int i = 0; i < 20; ++i) integrate(m2, c, kSensor, o);
    int kept2 = 0;
    for (int y = -5; y <= 5; ++y)
      for (int z = 0; z <= 10; ++z) kept2 += m2.occupied(VoxelIndex(20, y, z));
    EXPECT_LT(kept2, static_cast<int>(prior) / 2);
  }
}

TEST(Integrate, GrazingGuardProtectsAFloorSeenAtAShallowAngle) {
  // A floor patch (x in [3, 4]) mapped by a sensor right above it; then a low sensor far away sees the
  // floor beyond it (x in [4, 6]) at a shallow angle, so its rays run through the patch's voxels just
  // before their endpoints. With the guard the patch survives; without it, it erodes.
  Eigen::Isometry3d high = Eigen::Isometry3d::Identity(), low = Eigen::Isometry3d::Identity();
  high.translation() = Eigen::Vector3d(3.55, 0.05, 2.6);
  low.translation() = Eigen::Vector3d(0.05, 0.05, 0.45);
  auto floor_points = [](const Eigen::Isometry3d& T, double x0, double x1) {
    SemanticCloud c;
    const Eigen::Isometry3d Tsw = T.inverse();
    for (double x = x0 + 0.01; x < x1; x += 0.02)
      for (double y = -0.49; y < 0.5; y += 0.02)
        c.push_back_label((Tsw * Eigen::Vector3d(x, y, 0.02)).cast<float>(), kFloor, 0.8f);
    return c;
  };
  const SemanticCloud patch = floor_points(high, 3.0, 4.0), beyond = floor_points(low, 4.0, 6.0);
  int kept[2] = {0, 0};
  std::size_t skipped = 0;
  for (int run = 0; run < 4; ++run) {  // without / with the guard, by crossing tests and by walks
    const int guard = run % 2;
    VoxelMap m;
    IntegrateOptions o;
    o.grazing_guard = guard == 1;
    if (run >= 2) o.free_space.method = FreeSpaceOptions::Method::kWalks;
    for (int i = 0; i < 3; ++i) integrate(m, patch, high, o);
    EXPECT_EQ(m.size(), 100u);
    for (int i = 0; i < 10; ++i) skipped += integrate(m, beyond, low, o).grazing_skipped;
    int k = 0;
    for (VoxelMap::Slot s = 0; s < m.size(); ++s) k += m.center_of(m.index(s)).x() < 4.0;
    if (run < 2)
      kept[guard] = k;
    else
      EXPECT_EQ(k, kept[guard]) << "walks and crossing tests free the same voxels (guard " << guard << ")";
  }
  EXPECT_GT(skipped, 0u);
  EXPECT_LT(kept[0], 80) << "without the guard the shallow rays erode the patch";
  EXPECT_EQ(kept[1], 100) << "without guard " << kept[0] << ", with guard " << kept[1];
}

TEST(Integrate, SharedRayPrefixesApproximateTheFullTraversal) {
  // A wall with a box in front of it, seen from 1 m up: the fast mode walks fewer voxels, each at most
  // once per frame, and misses little of the full traversal's free space.
  SemanticCloud c;
  add_x_plane(c, kSensor, 4.025, -1.975, 1.975, 0.025, 2.475, kWall);
  add_box(c, kSensor, {2.025, -0.475, 0.025}, {2.475, 0.475, 0.475}, kTable);
  VoxelMap m;
  integrate(m, c, kSensor);
  const auto ends = unique_endpoints(c, kSensor, m.resolution());
  const Eigen::Vector3d origin = kSensor.translation() / m.resolution();
  auto count_visits = [&](const FreeSpaceOptions& fo, std::size_t* unique) {
    std::vector<VoxelKey> keys;
    WalkedSet walked;
    cast_free_space<OccupancyFilter::kBlockShift>(
        origin, ends, fo, walked, [](const VoxelIndex&) {}, [](int, int, int) { return false; },
        [&](int x, int y, int z) {
          keys.push_back(pack_key(x, y, z));
          return true;
        });
    const std::size_t visits = keys.size();
    std::sort(keys.begin(), keys.end());
    *unique = std::unique(keys.begin(), keys.end()) - keys.begin();
    return visits;
  };
  FreeSpaceOptions exact, fast;
  exact.shared_prefixes = false;
  std::size_t u_exact = 0, u_fast = 0;
  const std::size_t v_exact = count_visits(exact, &u_exact), v_fast = count_visits(fast, &u_fast);
  EXPECT_EQ(v_fast, u_fast) << "a voxel is walked at most once per frame";
  EXPECT_LT(v_fast, v_exact / 2);
  EXPECT_GT(u_fast, u_exact * 98 / 100);
  const FreeSpaceComparison cmp = compare_free_space(m, kSensor.translation(), ends, fast);
  EXPECT_LE(cmp.missed, cmp.exact / 100);
  EXPECT_LE(cmp.extra, cmp.exact / 100);
  const FreeSpaceComparison same = compare_free_space(m, kSensor.translation(), ends, exact);
  EXPECT_EQ(same.missed + same.extra, 0u);
}

TEST(Integrate, CrossingTestsGiveTheMapOfTheFullTraversal) {
  // A furnished corner seen from a sensor that moves and turns between frames, with a box that moves
  // away (its voxels get freed): crossing tests and the full traversal build the same map, frame by frame.
  auto scene = [](int f, const Eigen::Isometry3d& T) {
    SemanticCloud c;
    add_x_plane(c, T, 4.025, -1.975, 1.975, 0.025, 2.475, kWall);
    const double shift = f < 3 ? 0.0 : 0.8;
    add_box(c, T, {2.025, -0.475 + shift, 0.025}, {2.475, 0.475 + shift, 0.475}, kTable);
    add_box(c, T, {3.025, 1.025, 0.025}, {3.325, 1.325, 0.875}, kChair, 0.7f);
    const Eigen::Isometry3d Tsw = T.inverse();
    for (double x = 0.825; x < 4.0; x += 0.05)
      for (double y = -1.975; y < 2.0; y += 0.05)
        c.push_back_label((Tsw * Eigen::Vector3d(x, y, 0.025)).cast<float>(), kFloor, 0.8f);
    return c;
  };
  IntegrateOptions crossings, exact;
  crossings.free_space.method = FreeSpaceOptions::Method::kCrossings;
  exact.free_space.method = FreeSpaceOptions::Method::kWalks;
  exact.free_space.shared_prefixes = false;
  Integrator ic(crossings), ie(exact);
  VoxelMap mc, me;
  std::size_t freed = 0, tested = 0;
  for (int f = 0; f < 8; ++f) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(0.013 + 0.07 * f, -0.31 + 0.05 * f, 1.937);
    T.rotate(Eigen::AngleAxisd(0.04 * f - 0.1, Eigen::Vector3d::UnitZ()));
    const SemanticCloud c = scene(f, T);
    const IntegrationStats sc = ic.integrate(mc, c, T), se = ie.integrate(me, c, T);
    ASSERT_TRUE(sc.crossing_tests_used);
    ASSERT_FALSE(se.crossing_tests_used);
    EXPECT_EQ(sc.freed, se.freed) << "frame " << f;
    freed += sc.freed;
    tested += sc.probes;
    std::string why;
    EXPECT_TRUE(same_map(mc, me, &why)) << "frame " << f << ": " << why;
  }
  EXPECT_GT(freed, 20u);  // the moved table's voxels, at least
  EXPECT_GT(tested, 100u);
}

TEST(Integrate, AutoWalksWhenTheMapIsLargeOrTheCloudPanoramic) {
  SemanticCloud wall;
  add_x_plane(wall, kSensor, 3.0, -0.475, 0.475, 0.025, 0.975, kWall);
  VoxelMap small;
  EXPECT_TRUE(integrate(small, wall, kSensor).crossing_tests_used);
  // 400 000 stored voxels elsewhere: scanning them would cost more than the rays' ≈ 3 000 voxel steps.
  VoxelMap big;
  for (int i = 0; i < 400000; ++i) big.find_or_insert({1000 + i % 100, (i / 100) % 100, i / 10000});
  EXPECT_FALSE(integrate(big, wall, kSensor).crossing_tests_used);
  // Rays in every direction (a sensor inside a box of walls) do not fit one projection.
  SemanticCloud around;
  for (double x : {-2.0, 2.0}) add_x_plane(around, kSensor, 0.05 + x, -1.0, 1.0, 0.0, 2.0, kWall);
  for (double a = 0; a < 6.28; a += 0.05)
    around.push_back_label(
        (kSensor.inverse() * Eigen::Vector3d(0.05 + 1.5 * std::cos(a), 0.05 + 1.5 * std::sin(a), 1.0)).cast<float>(),
        kWall, 0.8f);
  VoxelMap m;
  IntegrateOptions forced;
  forced.free_space.method = FreeSpaceOptions::Method::kCrossings;
  EXPECT_FALSE(integrate(m, around, kSensor, forced).crossing_tests_used);
}

}  // namespace
}  // namespace edgescene::map
