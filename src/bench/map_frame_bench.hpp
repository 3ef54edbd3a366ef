#pragma once
// The single-frame part of `bench map`: one 848×480 depth frame of the furnished room (sim/room_depth.hpp:
// D455-like camera 2.6 m high looking down, 5 cm voxel filter, 16-class probabilities) integrated again
// and again into our map in each free-space mode, against the traversal floor and OctoMap; then the map's
// hash-table choice replayed on that frame's access pattern.
#include <nlohmann/json_fwd.hpp>

#include "bench/timing.hpp"

namespace edgescene::bench {

/// Each method warms up on the frame once (the first frame builds the map), then `reps` rounds of the
/// steady state, one of each method per round (OctoMap every 4th round, at least 3 times) so that a burst
/// of load on a shared machine hits them alike. Returns the medians (`*_ms`), minima (`min_ms`), ratios,
/// the frame's counts (`frame`, `crossings`, `free_space`), memory figures and `hash_tables`
/// (max(3, reps/4) repetitions).
nlohmann::json bench_map_frame(int reps, const Progress& progress = {});

}  // namespace edgescene::bench
