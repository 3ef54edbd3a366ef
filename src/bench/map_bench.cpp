#include "bench/map_bench.hpp"

#include <algorithm>
#include <nlohmann/json.hpp>

#include "bench/map_frame_bench.hpp"
#include "bench/map_sequence_bench.hpp"
#include "bench/occlusion_bench.hpp"

namespace edgescene::bench {

nlohmann::json bench_map(const MapBenchOptions& o) {
  const int reps_small = std::max(3, o.reps / 4);
  nlohmann::json j = bench_map_frame(o.reps, o.progress);
  j["occlusion"] = bench_occlusion(reps_small, o.progress);
  j["datasets"] = bench_map_sequences(o.rgbd_root, reps_small, o.progress);
  return j;
}

}  // namespace edgescene::bench
