#pragma once
// `edgescene bench cloud` as a library call: the sensor's semantic point cloud chain, stage by stage, on
// one 848×480 depth frame of the furnished room (sim::render_depth) with 16-class logits from the rendered
// labels and detection boxes of the table, chairs, monitor and person; beside PCL's VoxelGrid +
// StatisticalOutlierRemoval on the same points when the build has PCL (bench/pcl_baseline.hpp).
#include <nlohmann/json_fwd.hpp>

#include "bench/timing.hpp"

namespace edgescene::bench {

struct CloudBenchOptions {
  int reps = 20;  ///< timed runs of the chain (median reported); PCL runs max(1, reps/2) times
  /// Threads of the threaded run beside the single-threaded one (0 = hardware threads, 1 = only the
  /// single-threaded run, which is the headline, comparable with PCL's single-threaded chain).
  int threads = 0;
  Progress progress;  ///< progress reports (empty: silent)
};

/// Stage medians (`stages`, `total_ms`, `filters_ms`), the threaded run's (`threaded`, null when not run),
/// the chain's counts and, when built with PCL, `pcl_ms`, `pcl_points`, `ratio_pcl` (null otherwise).
nlohmann::json bench_cloud(const CloudBenchOptions& options);

}  // namespace edgescene::bench
