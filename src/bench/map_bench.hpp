#pragma once
// `edgescene bench map` as a library call: the room frame (bench/map_frame_bench.hpp), the occlusion
// queries in the hall (bench/occlusion_bench.hpp) and the RGB-D sequences (bench/map_sequence_bench.hpp).
#include <nlohmann/json_fwd.hpp>
#include <string>

#include "bench/timing.hpp"

namespace edgescene::bench {

struct MapBenchOptions {
  int reps = 20;          ///< timed rounds on the frame; occlusion, hash tables and sequences run max(3, reps/4)
  std::string rgbd_root;  ///< folder with the RGB-D sequences (missing ones are skipped)
  Progress progress;      ///< progress reports (empty: silent)
};

/// The frame bench's object with `occlusion` and `datasets` (array) added.
nlohmann::json bench_map(const MapBenchOptions& options);

}  // namespace edgescene::bench
