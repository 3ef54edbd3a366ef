#pragma once
// The RGB-D sequence part of `bench map`: real posed depth sequences (slambook layout) integrated frame by
// frame into our map in each free-space mode and into OctoMap.
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "bench/timing.hpp"

namespace edgescene::bench {

/// The sequences `bench map` looks for under its --rgbd folder.
const std::vector<std::string>& map_bench_sequences();

/// Per sequence found under `rgbd_root` (those missing are skipped with a note on stderr): mean ms per
/// frame, median over `reps` fresh runs (OctoMap over max(1, reps/2)), for the default method, the walks
/// with shared prefixes, the full traversal, points only and OctoMap (plain and discretized at 10 cm);
/// the default's final map against the full traversal's; voxel and node counts. A JSON array.
nlohmann::json bench_map_sequences(const std::string& rgbd_root, int reps, const Progress& progress = {});

}  // namespace edgescene::bench
