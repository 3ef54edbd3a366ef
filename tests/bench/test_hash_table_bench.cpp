#include <gtest/gtest.h>

#include <set>

#include "bench/hash_table_bench.hpp"

namespace edgescene::bench {
namespace {

// Every table answers the same probes; hits count duplicates in `probes` each time.
TEST(HashTableBench, EveryTableFindsExactlyTheStoredProbes) {
  std::vector<map::VoxelKey> stored, probes;
  for (int x = 0; x < 10; ++x)
    for (int y = 0; y < 10; ++y)
      for (int z = 0; z < 10; ++z) stored.push_back(map::pack_key(x, y, z));
  for (int x = -4; x < 11; ++x)
    for (int y = 5; y < 20; ++y)
      for (int z = -2; z < 3; ++z) probes.push_back(map::pack_key(x, y, z));
  probes.push_back(map::pack_key(3, 3, 3));
  probes.push_back(map::pack_key(3, 3, 3));
  const std::set<map::VoxelKey> in(stored.begin(), stored.end());
  std::size_t expected = 0;
  for (map::VoxelKey k : probes) expected += in.count(k);
  ASSERT_GT(expected, 2u);
  ASSERT_LT(expected, probes.size());
  const auto timings = bench_hash_tables(stored, probes, 2);
  ASSERT_GE(timings.size(), 2u);  // absl and std always; tsl::robin_map when found
  EXPECT_EQ(timings.front().name, "absl::flat_hash_map");
  EXPECT_EQ(timings.back().name, "std::unordered_map");
  for (const auto& t : timings) {
    EXPECT_EQ(t.hits, expected) << t.name;
    EXPECT_GE(t.insert_ms, 0) << t.name;
    EXPECT_GE(t.probe_ms, 0) << t.name;
  }
}

TEST(HashTableBench, NoProbesNoHits) {
  const std::vector<map::VoxelKey> stored = {map::pack_key(1, 2, 3)};
  for (const auto& t : bench_hash_tables(stored, {}, 1)) EXPECT_EQ(t.hits, 0u) << t.name;
}

}  // namespace
}  // namespace edgescene::bench
