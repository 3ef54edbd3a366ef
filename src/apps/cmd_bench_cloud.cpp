// `edgescene bench cloud`: the sensor's semantic point cloud chain, stage by stage, on one 848×480 depth
// frame of the furnished room, single-threaded (the headline numbers, like PCL's) and with --threads,
// alternating; beside PCL's VoxelGrid + StatisticalOutlierRemoval when the build has PCL. The measurement
// is bench/cloud_bench.hpp.
#include <nlohmann/json.hpp>

#include "apps/command.hpp"
#include "apps/output.hpp"
#include "bench/cloud_bench.hpp"

namespace edgescene::apps {
namespace {

void print_stages(const nlohmann::json& j) {
  const bool t = !j["threaded"].is_null();
  std::vector<std::vector<std::string>> rows;
  auto cell = [&](const nlohmann::json& v) { return fmt(v.get<double>(), 3); };
  for (const auto& [name, v] : j["stages"].items())
    rows.push_back({name, cell(v), t ? cell(j["threaded"]["stages"][name]) : "-"});
  rows.push_back({"total", cell(j["total_ms"]), t ? cell(j["threaded"]["total_ms"]) : "-"});
  rows.push_back({"voxel + outlier (ours)", cell(j["filters_ms"]), t ? cell(j["threaded"]["filters_ms"]) : "-"});
  rows.push_back({"voxel + outlier (PCL)", j["pcl_ms"].is_null() ? "not built" : cell(j["pcl_ms"]), "-"});
  const std::string threaded_head =
      t ? "median ms, " + std::to_string(j["threaded"]["threads"].get<int>()) + " threads" : "threaded (not run)";
  print_table({"stage", "median ms, 1 thread", threaded_head}, rows);
}

const CommandRegistrar kRegistrar([](CLI::App& root) {
  CLI::App& bench = group(root, "bench", "side-by-side benchmarks");
  auto* cmd = bench.add_subcommand("cloud", "semantic point cloud chain, stage by stage, vs PCL VoxelGrid + SOR");
  auto json = std::make_shared<bool>(false);
  auto opts = std::make_shared<bench::CloudBenchOptions>();
  opts->progress = progress;
  cmd->add_flag("--json", *json, "one JSON object on stdout");
  cmd->add_option("--reps", opts->reps, "timed repetitions (median reported)")->check(CLI::Range(1, 1000));
  cmd->add_option("--threads", opts->threads,
                  "threads of the threaded run beside the single-threaded one (0 = hardware threads, 1 = only "
                  "the single-threaded run)")
      ->check(CLI::Range(0, 256));
  cmd->callback([=] {
    const nlohmann::json j = bench::bench_cloud(*opts);
    if (*json)
      print_json(j);
    else
      print_stages(j);
  });
});

}  // namespace
}  // namespace edgescene::apps
