#include "bench/hash_table_bench.hpp"
#include "core/order_statistics.hpp"

#include <absl/container/flat_hash_map.h>

#include <algorithm>
#include <chrono>
#include <unordered_map>

#ifdef EDGESCENE_HAVE_ROBIN_MAP  // set by src/CMakeLists.txt when tsl-robin-map (Debian robin-map-dev) is found
#include <tsl/robin_map.h>
#endif

namespace edgescene::bench {

using map::VoxelKey;

namespace {

// splitmix64 finaliser: std::hash<uint64_t> is the identity, which clusters packed keys.
struct Mix {
  std::size_t operator()(VoxelKey k) const {
    k ^= k >> 30;
    k *= 0xbf58476d1ce4e5b9ull;
    k ^= k >> 27;
    k *= 0x94d049bb133111ebull;
    return static_cast<std::size_t>(k ^ (k >> 31));
  }
};

template <typename Table>
HashTableTiming run(const std::string& name, std::span<const VoxelKey> stored, std::span<const VoxelKey> probes,
                    int reps) {
  using clock = std::chrono::steady_clock;
  HashTableTiming t;
  t.name = name;
  std::vector<double> ins, pro;
  for (int r = 0; r < std::max(1, reps); ++r) {
    Table table;
    auto t0 = clock::now();
    table.reserve(stored.size());
    std::uint32_t slot = 0;
    for (VoxelKey k : stored) table.try_emplace(k, slot++);
    auto t1 = clock::now();
    std::size_t hits = 0;
    for (VoxelKey k : probes) hits += table.find(k) != table.end();
    auto t2 = clock::now();
    ins.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    pro.push_back(std::chrono::duration<double, std::milli>(t2 - t1).count());
    t.hits = hits;
  }
  t.insert_ms = median(ins);
  t.probe_ms = median(pro);
  return t;
}

}  // namespace

std::vector<HashTableTiming> bench_hash_tables(std::span<const VoxelKey> stored, std::span<const VoxelKey> probes,
                                               int reps) {
  std::vector<HashTableTiming> out;
  out.push_back(run<absl::flat_hash_map<VoxelKey, std::uint32_t>>("absl::flat_hash_map", stored, probes, reps));
#ifdef EDGESCENE_HAVE_ROBIN_MAP
  out.push_back(run<tsl::robin_map<VoxelKey, std::uint32_t, Mix>>("tsl::robin_map", stored, probes, reps));
#endif
  out.push_back(run<std::unordered_map<VoxelKey, std::uint32_t, Mix>>("std::unordered_map", stored, probes, reps));
  return out;
}

}  // namespace edgescene::bench
