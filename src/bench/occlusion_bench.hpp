#pragma once
// The occlusion-query part of `bench map`: queries as the feedback builder asks them in the simulated
// hall, timed with and without tile jumps.
#include <nlohmann/json_fwd.hpp>

#include "bench/timing.hpp"

namespace edgescene::bench {

/// The prior map of the default hall plus the furniture's surfaces (5 cm samples), the 20 cameras of the
/// hall rig, and for each camera the joints of a person standing at every point of a 1 m grid that the
/// camera sees (COCO joint heights 0.08 … 1.66 m, ±0.2 m sideways). The two walks run interleaved, `reps`
/// times; returns {queries, map_voxels, occluded, flags_differ, us_per_query, us_per_query_no_jumps, speedup}.
nlohmann::json bench_occlusion(int reps, const Progress& progress = {});

}  // namespace edgescene::bench
