#include <gtest/gtest.h>

#include <vector>

#include "bench/map_difference.hpp"

namespace edgescene::bench {
namespace {

// A voxel at v whose most probable class is cls (log-likelihood 3 on cls, 0 elsewhere).
void add(map::VoxelMap& m, const map::VoxelIndex& v, int cls) {
  std::vector<float> l(m.num_classes(), 0.f);
  l[cls] = 3.f;
  m.fuse(m.find_or_insert(v), l);
}

TEST(MapDifference, CountsVoxelsOnEitherSideAndArgmaxChanges) {
  map::VoxelMap a, b;
  add(a, {0, 0, 0}, 2);
  add(b, {0, 0, 0}, 2);
  add(a, {1, 0, 0}, 3);
  add(b, {1, 0, 0}, 3);
  MapDifference d = compare_maps(a, b);
  EXPECT_EQ(d.only_a + d.only_b + d.argmax_differs, 0u);
  ASSERT_EQ(a.best_class(a.find_key(map::pack_key(1, 0, 0))).cls, 3);
  add(a, {5, 5, 5}, 1);
  add(a, {6, 5, 5}, 1);
  add(b, {-4, 0, 2}, 1);
  add(b, {1, 0, 0}, 7);  // twice: 7 outweighs 3
  add(b, {1, 0, 0}, 7);
  ASSERT_EQ(b.best_class(b.find_key(map::pack_key(1, 0, 0))).cls, 7);
  d = compare_maps(a, b);
  EXPECT_EQ(d.only_a, 2u);
  EXPECT_EQ(d.only_b, 1u);
  EXPECT_EQ(d.argmax_differs, 1u);
  const MapDifference r = compare_maps(b, a);  // symmetric up to the swap
  EXPECT_EQ(r.only_a, 1u);
  EXPECT_EQ(r.only_b, 2u);
  EXPECT_EQ(r.argmax_differs, 1u);
}

}  // namespace
}  // namespace edgescene::bench
