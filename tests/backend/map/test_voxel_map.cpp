#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "backend/map/voxel_map.hpp"

namespace edgescene::map {
namespace {

TEST(VoxelKey, PackUnpackAndNoAliasingFarAway) {
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> d(kIndexMin, kIndexMax);
  for (int i = 0; i < 10000; ++i) {
    const VoxelIndex v(d(rng), d(rng), d(rng));
    ASSERT_EQ(unpack_key(pack_key(v)), v);
  }
  // The original's 30 m cube aliases x and x + 300 cells; keys here do not.
  EXPECT_NE(pack_key({0, 0, 0}), pack_key({300, 0, 0}));
  EXPECT_NE(pack_key({-1, 0, 0}), pack_key({kIndexMax, 0, 0}));
  EXPECT_TRUE(index_in_range(kIndexMax, kIndexMin, 0));
  EXPECT_FALSE(index_in_range(std::int64_t{kIndexMax} + 1, 0, 0));
  EXPECT_EQ(voxel_index(Eigen::Vector3d(-0.01, 0.0, 0.19), 10.0), VoxelIndex(-1, 0, 1));
}

TEST(VoxelMap, InsertFindEraseKeepsIndexConsistent) {
  VoxelMap m;
  std::vector<VoxelIndex> idx;
  for (int i = 0; i < 500; ++i) idx.emplace_back(i * 7 - 1000, (i * 13) % 50 - 25, i % 5);
  for (const auto& v : idx) {
    bool fresh = false;
    const auto s = m.find_or_insert(v, &fresh);
    EXPECT_TRUE(fresh);
    m.state(s).occupancy = static_cast<std::int16_t>(v.x());
  }
  EXPECT_EQ(m.size(), idx.size());
  bool fresh = true;
  m.find_or_insert(idx[3], &fresh);
  EXPECT_FALSE(fresh);
  // Erase every third voxel; the others must still resolve to their own data.
  for (std::size_t i = 0; i < idx.size(); i += 3) m.erase(m.find(idx[i]));
  for (std::size_t i = 0; i < idx.size(); ++i) {
    const auto s = m.find(idx[i]);
    if (i % 3 == 0) {
      EXPECT_EQ(s, VoxelMap::kNoSlot);
      EXPECT_FALSE(m.occupied(idx[i]));
    } else {
      ASSERT_NE(s, VoxelMap::kNoSlot);
      EXPECT_EQ(m.index(s), idx[i]);
      EXPECT_EQ(m.state(s).occupancy, static_cast<std::int16_t>(idx[i].x()));
      EXPECT_TRUE(m.maybe_stored(idx[i].x(), idx[i].y(), idx[i].z()));
    }
  }
  EXPECT_EQ(m.size(), idx.size() - (idx.size() + 2) / 3);
  m.rebuild_filter();
  EXPECT_FALSE(m.maybe_stored(idx[0].x(), idx[0].y(), idx[0].z()) && m.find(idx[0]) != VoxelMap::kNoSlot);
  EXPECT_GT(m.bytes_per_voxel(), 40.0);
  EXPECT_LT(m.bytes_per_voxel(), 400.0);
}

TEST(VoxelMap, QuantisedSemanticsRoundTripAndFuse) {
  VoxelMap m;
  const auto s = m.find_or_insert({1, 2, 3});
  std::vector<float> l(16);
  m.log_probs(s, l);
  for (float x : l) EXPECT_NEAR(x, -std::log(16.f), 2e-4f);  // uniform on creation
  std::vector<float> like(16, std::log(0.02f));
  like[8] = std::log(0.7f);
  // Direct product after 3 observations: p8 ∝ 0.7³, others ∝ 0.02³.
  for (int i = 0; i < 3; ++i) m.fuse(s, like);
  m.log_probs(s, l);
  const double z = std::pow(0.7, 3) + 15 * std::pow(0.02, 3);
  EXPECT_NEAR(std::exp(l[8]), std::pow(0.7, 3) / z, 1e-3);
  EXPECT_NEAR(std::exp(l[0]), std::max(std::pow(0.02, 3) / z, 1e-4), 2e-5);
  const ClassProb best = m.best_class(s);
  EXPECT_EQ(best.cls, 8);
  EXPECT_NEAR(best.prob, std::pow(0.7, 3) / z, 1e-3);
  m.reset_semantics(s);
  m.log_probs(s, l);
  EXPECT_NEAR(l[8], -std::log(16.f), 2e-4f);
}

TEST(ClassFusion, Avx2AndBaselineGiveIdenticalCodesAndMatchTheLogFusion) {
  // Random posteriors and likelihood products (from one-hot-like to flat, at scales down to 1e-36), fused
  // by the dispatching kernel (the AVX2 copy where the CPU has it), by the baseline copy, and by
  // VoxelMap::fuse on log-likelihoods: the two kernels agree to the bit, and with the log form to within
  // one code step plus fast_log's error.
  RecordProperty("avx2", class_fusion_uses_avx2() ? "yes" : "no (both calls run the baseline copy)");
  VoxelMap a, b, c;
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  std::uniform_int_distribution<int> code(0, 65535), cls(0, 15), exp10(0, 36);
  float prod[16], ll[16];
  int max_diff = 0;
  for (int i = 0; i < 5000; ++i) {
    const auto sa = a.find_or_insert({i, 0, 0}), sb = b.find_or_insert({i, 0, 0}), sc = c.find_or_insert({i, 0, 0});
    auto ka = a.codes(sa), kb = b.codes(sb), kc = c.codes(sc);
    for (int k = 0; k < 16; ++k) ka[k] = kb[k] = kc[k] = static_cast<std::uint16_t>(code(rng));
    const float scale = std::pow(10.f, -static_cast<float>(exp10(rng)));
    for (int k = 0; k < 16; ++k) prod[k] = (i % 3 == 0 ? 1e-4f : u(rng)) * scale;
    prod[cls(rng)] = scale;
    for (int k = 0; k < 16; ++k) ll[k] = std::log(std::max(prod[k], 1e-37f));
    a.fuse_products(&sa, prod, 1);
    fuse_likelihood_product_baseline(kb.data(), prod, a.options().log_prob_floor / 65535.f,  // VoxelMap's code scale
                                     a.options().log_prob_floor);
    c.fuse(sc, ll);
    for (int k = 0; k < 16; ++k) {
      ASSERT_EQ(ka[k], kb[k]) << "case " << i << " class " << k;
      max_diff = std::max(max_diff, std::abs(static_cast<int>(ka[k]) - static_cast<int>(kc[k])));
    }
  }
  EXPECT_LE(max_diff, 1);
  // A batch gives the codes of one voxel at a time.
  VoxelMap d = b;
  std::vector<VoxelMap::Slot> slots;
  std::vector<float> prods;
  for (int i = 0; i < 300; ++i) {
    slots.push_back(static_cast<VoxelMap::Slot>((i * 37) % 5000));
    for (int k = 0; k < 16; ++k) prods.push_back(std::pow(10.f, -static_cast<float>(exp10(rng))) * (0.01f + u(rng)));
  }
  for (std::size_t i = 0; i < slots.size(); ++i) b.fuse_products(&slots[i], prods.data() + i * 16, 1);
  d.fuse_products(slots.data(), prods.data(), slots.size());
  for (VoxelMap::Slot s = 0; s < 5000; ++s) {
    const auto kb = b.codes(s), kd = d.codes(s);
    ASSERT_TRUE(std::equal(kb.begin(), kb.end(), kd.begin())) << "slot " << s;
  }
}

TEST(VoxelMap, OccupancyClampsAndMissReportsTransition) {
  VoxelMapOptions o;
  VoxelMap m(o);
  const auto s = m.find_or_insert({0, 0, 0});
  for (int i = 0; i < 10; ++i) m.hit(s);
  EXPECT_FLOAT_EQ(m.occupancy_log_odds(s), o.max_occupancy);
  int misses = 0;
  while (!m.miss(s)) ++misses;
  // Occupancy is kept in exact 1/1000 steps: a saturated voxel leaves "occupied" at the miss that takes it to ≤ 0.
  const long clamp = std::lround(o.max_occupancy * 1000), step = std::lround(-o.miss * 1000);
  EXPECT_EQ(misses + 1, (clamp + step - 1) / step);
  EXPECT_EQ(misses + 1, 3);  // the defaults: a moved chair is gone within 3 map updates
  m.state(s).flags |= VoxelState::kPrior;
  EXPECT_FALSE(m.miss(s));  // prior voxels never leave "occupied"
  EXPECT_TRUE(m.occupied(s));
}

TEST(VoxelMap, NormalOfAPlanarPatch) {
  VoxelMap m;
  const auto s = m.find_or_insert({0, 0, 0});
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) m.add_point(s, Eigen::Vector3f(0.02f * i, 0.02f * j, 0.05f));
  EXPECT_EQ(m.state(s).count, 16);
  Eigen::Vector3f n;
  ASSERT_TRUE(m.normal(s, &n));
  EXPECT_NEAR(std::abs(n.z()), 1.f, 1e-4f);
  EXPECT_NEAR(m.geometry(s).mean.x(), 0.03f, 1e-6f);
  EXPECT_NEAR(m.geometry(s).mean.z(), 0.05f, 1e-6f);
  const auto line = m.find_or_insert({1, 0, 0});
  for (int i = 0; i < 8; ++i) m.add_point(line, Eigen::Vector3f(0.1f + 0.01f * i, 0, 0));
  EXPECT_FALSE(m.normal(line, &n));
}

}  // namespace
}  // namespace edgescene::map
