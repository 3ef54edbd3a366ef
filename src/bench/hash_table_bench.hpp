#pragma once
// The measurement behind the map's hash table choice (docs/map.md): the map's two access patterns —
// find-or-insert of endpoint keys, and find-only probes of the voxels the free-space rays traverse —
// replayed on absl::flat_hash_map, tsl::robin_map (when CMake found it) and
// std::unordered_map, all keyed by the packed 64-bit voxel key with a 32-bit slot as value.
#include <span>
#include <string>
#include <vector>

#include "backend/map/voxel_key.hpp"

namespace edgescene::bench {

struct HashTableTiming {
  std::string name;
  double insert_ms = 0;  ///< building a table from `stored` (reserved up front), median of reps
  double probe_ms = 0;   ///< probing every key of `probes` once, median of reps
  std::size_t hits = 0;  ///< probes that found a key (identical across tables: a correctness check)
};

std::vector<HashTableTiming> bench_hash_tables(std::span<const map::VoxelKey> stored,
                                               std::span<const map::VoxelKey> probes, int reps = 5);

}  // namespace edgescene::bench
