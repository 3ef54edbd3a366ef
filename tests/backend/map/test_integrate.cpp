// Integration of semantic clouds into the map: binning and Bayesian fusion, bad input, person points,
// the numbering paths. Free space: test_free_space.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <tuple>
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

TEST(Integrate, BinsPointsAndFusesClasses) {
  VoxelMap m;
  SemanticCloud c;
  add_x_plane(c, kSensor, 3.0, -0.475, 0.475, 0.025, 0.975, kWall);  // 20×20 points on a 1 m × 1 m wall
  const auto st = integrate(m, c, kSensor);
  EXPECT_EQ(st.points_in, c.size());
  EXPECT_EQ(st.points_fused, c.size());
  EXPECT_EQ(st.nonfinite + st.out_of_range + st.person_points, 0u);
  EXPECT_EQ(m.size(), 100u);  // 10 × 10 voxels, each with 2 × 2 points
  EXPECT_EQ(st.endpoints, 100u);
  EXPECT_TRUE(st.crossing_tests_used);
  EXPECT_EQ(st.probes, 0u);  // every stored voxel is an endpoint of this frame: nothing to test
  IntegrateOptions walks;
  walks.free_space.method = FreeSpaceOptions::Method::kWalks;
  VoxelMap mw;
  const auto sw = integrate(mw, c, kSensor, walks);
  EXPECT_FALSE(sw.crossing_tests_used);
  EXPECT_GT(sw.visits, 100u * 25);  // ≥ 30 cells per ray
  for (VoxelMap::Slot s = 0; s < m.size(); ++s) {
    EXPECT_EQ(m.state(s).count, 4);
    EXPECT_NEAR(m.occupancy_log_odds(s), m.options().hit, 1e-6);
    // 4 points at p = 0.8 vs 0.2/15: posterior ∝ 0.8⁴ against (0.2/15)⁴, i.e. ≈ 1 − 15·(1/60)⁴.
    const ClassProb b = m.best_class(s);
    EXPECT_EQ(b.cls, kWall);
    EXPECT_NEAR(b.prob, 1.0 / (1.0 + 15 * std::pow((0.2 / 15) / 0.8, 4)), 1e-3);
  }
}

TEST(Integrate, NonFiniteAndOutOfRangePointsAreCountedAndSkipped) {
  VoxelMap m;
  SemanticCloud c;
  add_x_plane(c, kSensor, 2.0, 0.0, 0.2, 0.0, 0.2, kTable);
  const std::size_t good = c.size();
  const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
  c.push_back_label({nan, 0, 1}, kTable, 0.9f);
  c.push_back_label({0, inf, 1}, kTable, 0.9f);
  c.push_back_label({0, 0, -inf}, kTable, 0.9f);
  c.push_back_label({50, 0, 0}, kTable, 0.9f);    // beyond max_range
  c.push_back_label({0.1f, 0, 0}, kTable, 0.9f);  // inside min_range
  const auto st = integrate(m, c, kSensor);
  EXPECT_EQ(st.nonfinite, 3u);
  EXPECT_EQ(st.out_of_range, 2u);
  EXPECT_EQ(st.points_fused, good);
  for (VoxelMap::Slot s = 0; s < m.size(); ++s) EXPECT_TRUE(m.geometry(s).mean.allFinite());
  // A NaN probability row is treated as uniform, never poisons the voxel.
  SemanticCloud bad;
  const float row[16] = {nan, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  bad.push_back({2.0f, 0.f, 0.f}, row);
  integrate(m, bad, kSensor);
  std::vector<float> l(16);
  for (VoxelMap::Slot s = 0; s < m.size(); ++s) {
    m.log_probs(s, l);
    for (float x : l) ASSERT_TRUE(std::isfinite(x));
  }
}

TEST(Integrate, InvalidProbabilityEntriesCountAsZeroOrMakeTheRowUniform) {
  // NaN and negative entries count as 0: the row fuses exactly like its clean copy, to the code. An
  // entry of +inf (clamped to 1e30) leaves no finite normaliser: the row is counted and fuses nothing.
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  float dirty[16] = {nan, 0.5f, -0.25f, 0.2f, 0, 0, 0, -1e20f, 0, 0, 0.1f, 0, 0, 0, nan, 0.2f};
  float clean[16] = {0, 0.5f, 0, 0.2f, 0, 0, 0, 0, 0, 0, 0.1f, 0, 0, 0, 0, 0.2f};
  float infinite[16] = {0, 0.5f, inf, 0.2f, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  auto fused = [](const float* row, IntegrationStats* st) {
    VoxelMap m;
    SemanticCloud c;
    for (int i = 0; i < 5; ++i)
      c.push_back({2.0f + 0.01f * i, 0.02f, 0.03f}, std::span<const float>(row, 16));  // 1 voxel
    IntegrateOptions o;
    o.ray_cast = false;
    *st = integrate(m, c, kSensor, o);
    EXPECT_EQ(m.size(), 1u);
    const auto k = m.codes(0);
    return std::vector<std::uint16_t>(k.begin(), k.end());
  };
  IntegrationStats sd, sc, si;
  const std::vector<std::uint16_t> d = fused(dirty, &sd), c = fused(clean, &sc), i = fused(infinite, &si);
  EXPECT_EQ(d, c);
  EXPECT_EQ(sd.bad_probs, 0u);
  EXPECT_EQ(sd.points_fused, 5u);
  EXPECT_EQ(si.bad_probs, 5u);
  EXPECT_EQ(si.points_fused, 5u);  // the geometry still counts
  VoxelMap fresh;                  // the codes of a voxel that fused nothing (uniform), to within one code step
  const auto u = fresh.codes(fresh.find_or_insert({0, 0, 0}));
  for (int k = 0; k < 16; ++k) EXPECT_LE(std::abs(static_cast<int>(i[k]) - static_cast<int>(u[k])), 1) << k;
  EXPECT_GT(std::abs(static_cast<int>(c[1]) - static_cast<int>(u[1])), 1000);  // the clean row did fuse
}

TEST(Integrate, PersonPointsNeverStoredButStillClearSpace) {
  // The visible front of a standing person (x = 2.025) in front of a wall, which is seen beside them.
  SemanticCloud c;
  add_x_plane(c, kSensor, 2.025, -0.175, 0.175, 0.025, 1.725, kPerson, 0.9f);
  add_x_plane(c, kSensor, 4.025, -1.475, -0.525, 0.025, 1.975, kWall);
  add_x_plane(c, kSensor, 4.025, 0.525, 1.475, 0.025, 1.975, kWall);
  VoxelMap m;
  const auto st = integrate(m, c, kSensor);
  EXPECT_EQ(st.person_points, 8u * 35u);
  EXPECT_GT(m.size(), 300u);
  for (VoxelMap::Slot s = 0; s < m.size(); ++s) {
    EXPECT_NE(m.best_class(s).cls, kPerson);
    EXPECT_GT(m.center_of(m.index(s)).x(), 3.9);  // only wall voxels exist
  }
  // A person sitting down on a mapped chair: the chair stays (the rays end at the person), while a
  // stale voxel in the free space between the sensor and the person is cleared by the person's rays.
  VoxelMap m2;
  SemanticCloud chair;
  add_box(chair, kSensor, {2.025, -0.175, 0.025}, {2.325, 0.175, 0.425}, kChair);
  integrate(m2, chair, kSensor);
  const int chair_voxels = static_cast<int>(m2.size());
  const auto stale = m2.find_or_insert({15, 0, 7});  // 1.5 m out, on the rays to the person's chest
  m2.hit(stale);
  for (int i = 0; i < 10; ++i) integrate(m2, c, kSensor);
  EXPECT_EQ(count_class_in(m2, {1.95, -0.25, -0.05}, {2.35, 0.25, 0.5}, kChair), chair_voxels);
  EXPECT_EQ(m2.find({15, 0, 7}), VoxelMap::kNoSlot);
}

TEST(Integrate, IntegratingTheSameCloudTwiceKeepsArgmax) {
  VoxelMap m;
  SemanticCloud c;
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  std::vector<float> row(16);
  for (int i = 0; i < 3000; ++i) {
    for (float& p : row) p = u(rng);
    row[i % 16] += 0.5f;  // a clear winner per point, different classes mixed inside voxels
    c.push_back(Eigen::Vector3f(3.f + 0.5f * u(rng), -1.f + 2.f * u(rng), -1.f + 2.f * u(rng)), row);
  }
  integrate(m, c, kSensor);
  std::vector<int> first(m.size());
  for (VoxelMap::Slot s = 0; s < m.size(); ++s) first[s] = m.best_class(s).cls;
  const std::size_t n = m.size();
  const auto st = integrate(m, c, kSensor);
  ASSERT_EQ(m.size(), n);
  EXPECT_EQ(st.new_voxels, 0u);
  EXPECT_EQ(st.freed, 0u);
  int changed = 0;
  for (VoxelMap::Slot s = 0; s < m.size(); ++s) changed += m.best_class(s).cls != first[s];
  EXPECT_EQ(changed, 0);
}

TEST(Integrate, BinnedFusionEqualsSequentialPerPointFusion) {
  // 400 voxels on a wall 3 m away, 1–5 points each with random rows, shuffled so that the points of a
  // voxel are scattered through the cloud. Rows in [0.3, 1] keep every posterior above the floor, so
  // per-point Bayes (normalise after each point, floats) and the map's binned product must agree up
  // to the 16-bit quantisation (step 1.4e-4) and the fast log/exp errors.
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.3f, 1.f), jitter(-0.03f, 0.03f);
  std::uniform_int_distribution<int> count(1, 5);
  struct P {
    VoxelIndex v;
    Eigen::Vector3f p;
    std::vector<float> row;
  };
  std::vector<P> pts;
  for (int y = -10; y < 10; ++y)
    for (int z = 0; z < 20; ++z) {
      const VoxelIndex v(30, y, z);
      for (int k = count(rng); k > 0; --k) {
        P q{v, {}, std::vector<float>(16)};
        const Eigen::Vector3d c = (v.cast<double>() + Eigen::Vector3d::Constant(0.5)) * 0.1;
        q.p = (kSensor.inverse() * c).cast<float>() + Eigen::Vector3f(jitter(rng), jitter(rng), jitter(rng));
        for (float& x : q.row) x = u(rng);
        q.row[kPerson] = 0.3f;  // never the argmax: person points would not be fused
        pts.push_back(std::move(q));
      }
    }
  std::shuffle(pts.begin(), pts.end(), rng);
  SemanticCloud c;
  std::map<std::tuple<int, int, int>, std::vector<float>> expect;
  std::map<std::tuple<int, int, int>, int> n;
  for (const P& q : pts) {
    c.push_back(q.p, q.row);
    auto& post = expect[{q.v.x(), q.v.y(), q.v.z()}];
    if (post.empty()) {
      post.resize(16);
      uniform_log_probs(post);
    }
    std::vector<float> ll(16);
    log_probs_from_probs(q.row, ll);
    fuse_log_probs(post, ll);
    ++n[{q.v.x(), q.v.y(), q.v.z()}];
  }
  VoxelMap m;
  IntegrateOptions o;
  o.ray_cast = false;
  const auto st = integrate(m, c, kSensor, o);
  EXPECT_EQ(st.points_fused, pts.size());
  ASSERT_EQ(m.size(), expect.size());
  std::vector<float> got(16);
  double worst = 0;
  for (const auto& [key, post] : expect) {
    const auto s = m.find(VoxelIndex(std::get<0>(key), std::get<1>(key), std::get<2>(key)));
    ASSERT_NE(s, VoxelMap::kNoSlot);
    EXPECT_EQ(m.state(s).count, n[key]);
    m.log_probs(s, got);
    for (int k = 0; k < 16; ++k) worst = std::max(worst, double(std::abs(got[k] - post[k])));
  }
  EXPECT_LT(worst, 2e-4) << "largest |log p| difference";
}

TEST(Integrate, SortedAndGridNumberingGiveTheSameVoxels) {
  // Voxels are numbered through a dense grid over the frame's box, or by a sort when the box exceeds
  // 4 M cells. 2 000 points in a 1 m cube plus two points 15.6 m out on opposite sides (a 180³-cell box:
  // sorted) must fill the same voxels as the cube alone (grid) followed by the two far points.
  IntegrateOptions o;
  o.ray_cast = false;
  o.max_range = 20.0;
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  SemanticCloud cube, far, all;
  std::vector<float> row(16);
  for (int i = 0; i < 2000; ++i) {
    for (float& p : row) p = u(rng);
    cube.push_back(Eigen::Vector3f(2.f + u(rng), -0.5f + u(rng), -0.5f + u(rng)), row);
  }
  for (float sgn : {-1.f, 1.f}) {
    for (float& p : row) p = u(rng);
    far.push_back(Eigen::Vector3f(9.f, 9.f, 9.f) * sgn, row);
  }
  all = cube;
  for (std::size_t i = 0; i < far.size(); ++i)
    all.push_back(far.points[i], std::vector<float>(far.probs.begin() + i * 16, far.probs.begin() + (i + 1) * 16));
  VoxelMap sorted, grid;
  integrate(sorted, all, kSensor, o);
  integrate(grid, cube, kSensor, o);
  integrate(grid, far, kSensor, o);
  std::string why;
  EXPECT_GT(sorted.size(), 500u);
  EXPECT_TRUE(same_map(sorted, grid, &why)) << why;
}

TEST(Integrate, OtherClassCountsFuseThroughTheGenericPath) {
  // 8 classes (not the 16 of the fixed-size kernels): the same posterior as the 16-class test above
  // with 7 other classes, and a NaN entry counts as 0 as in the fixed path.
  VoxelMapOptions mo;
  mo.num_classes = 8;
  VoxelMap m(mo);
  SemanticCloud c;
  c.num_classes = 8;
  add_x_plane(c, kSensor, 3.0, -0.475, 0.475, 0.025, 0.975, 3);
  const auto st = integrate(m, c, kSensor);
  EXPECT_EQ(st.points_fused, c.size());
  ASSERT_EQ(m.size(), 100u);
  for (VoxelMap::Slot s = 0; s < m.size(); ++s) {
    const ClassProb b = m.best_class(s);
    EXPECT_EQ(b.cls, 3);
    EXPECT_NEAR(b.prob, 1.0 / (1.0 + 7 * std::pow((0.2 / 7) / 0.8, 4)), 1e-3);
  }
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float dirty[8] = {nan, 0.1f, 0.f, 0.7f, -1.f, 0.f, 0.2f, 0.f}, clean[8] = {0, 0.1f, 0, 0.7f, 0, 0, 0.2f, 0};
  auto codes = [&](const float* row) {
    VoxelMap one(mo);
    SemanticCloud d;
    d.num_classes = 8;
    for (int i = 0; i < 3; ++i) d.push_back({2.0f + 0.01f * i, 0.02f, 0.03f}, std::span<const float>(row, 8));
    IntegrateOptions o;
    o.ray_cast = false;
    integrate(one, d, kSensor, o);
    const auto k = one.codes(0);
    return std::vector<std::uint16_t>(k.begin(), k.end());
  };
  EXPECT_EQ(codes(dirty), codes(clean));
}

TEST(Integrate, RejectsMismatchedClassCount) {
  VoxelMap m;
  SemanticCloud c;
  c.num_classes = 8;
  c.push_back_label({1, 0, 0}, 1, 0.9f);
  EXPECT_THROW(integrate(m, c, kSensor), std::invalid_argument);
}

}  // namespace
}  // namespace edgescene::map
