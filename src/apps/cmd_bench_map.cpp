// `edgescene bench map`: the semantic voxel map against its traversal floor and OctoMap, on the same input,
// in one process (the measurement is bench/map_bench.hpp): one 848×480 depth frame of a furnished room,
// occlusion queries in the simulated hall and, when present, the real RGB-D sequences in shared/data/rgbd.
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <thread>

#include "apps/bench_util.hpp"
#include "apps/command.hpp"
#include "apps/output.hpp"
#include "bench/map_bench.hpp"

namespace edgescene::apps {
namespace {

double num(const nlohmann::json& v) { return v.get<double>(); }

// The frame's methods, ms per frame and relative to ours.
void print_frame(const nlohmann::json& j) {
  const double ours = num(j["ours_ms"]);
  auto row = [&](const char* name, const char* key) {
    return std::vector<std::string>{name, fmt(num(j[key]), 2), fmt(num(j[key]) / ours, 2)};
  };
  const nlohmann::json &f = j["frame"], &c = j["crossings"];
  std::printf(
      "848x480 room frame: %zu raw points, %zu after 5 cm filter, %zu endpoint voxels, %zu voxels walked "
      "(full traversal), %zu stored voxels crossing-tested (%zu ray-box tests); %zu voxels (%zu by the full "
      "traversal), %.1f B/voxel\n",
      f["raw_points"].get<std::size_t>(), f["points"].get<std::size_t>(), f["endpoints"].get<std::size_t>(),
      f["visits"].get<std::size_t>(), c["voxels_tested"].get<std::size_t>(), c["ray_box_tests"].get<std::size_t>(),
      j["voxels"].get<std::size_t>(), c["voxels_exact"].get<std::size_t>(), num(j["bytes_per_voxel"]));
  print_table(
      {"method", "ms/frame", "× ours"},
      {row("ours (ray casting by crossing tests)", "ours_ms"), row("ours, walks with shared prefixes", "ours_walks_ms"),
       row("ours, walks, full traversal (exact)", "ours_exact_ms"), row("ours (points only)", "points_only_ms"),
       row("traversal floor (no map access)", "floor_ms"), row("OctoMap insertPointCloud", "octomap_ms"),
       row("OctoMap insertPointCloud discretize", "octomap_discretize_ms")});
}

void print_tables(const nlohmann::json& j) {
  print_frame(j);
  std::printf("\n");
  std::vector<std::vector<std::string>> hrows;
  for (const auto& h : j["hash_tables"])
    hrows.push_back({h["name"], fmt(num(h["insert_ms"]), 3), fmt(num(h["probe_ms"]), 3)});
  print_table({"hash table (map access pattern)", "insert ms", "probe ms"}, hrows);
  const nlohmann::json& oc = j["occlusion"];
  std::printf("\nocclusion queries in the hall (%zu queries, %zu voxels, %zu occluded, %zu flags differ)\n",
              oc["queries"].get<std::size_t>(), oc["map_voxels"].get<std::size_t>(), oc["occluded"].get<std::size_t>(),
              oc["flags_differ"].get<std::size_t>());
  print_table({"walk", "us/query", "speed-up"},
              {{"tile jumps (default)", fmt(num(oc["us_per_query"]), 3), fmt(num(oc["speedup"]), 2)},
               {"every voxel (traverse_voxels)", fmt(num(oc["us_per_query_no_jumps"]), 3), "1.00"}});
  if (j["datasets"].empty()) return;
  std::printf("\n");
  std::vector<std::vector<std::string>> drows;
  for (const auto& d : j["datasets"])
    drows.push_back({d["name"], std::to_string(d["frames"].get<int>()), fmt(num(d["points_per_frame"]), 0),
                     fmt(num(d["ours_ms"]), 2), fmt(num(d["ours_walks_ms"]), 2), fmt(num(d["points_only_ms"]), 2),
                     fmt(num(d["octomap_ms"]), 2), fmt(num(d["octomap_discretize_ms"]), 2),
                     std::to_string(d["voxels"].get<std::size_t>())});
  print_table({"sequence", "frames", "points/frame", "ours ms", "walks ms", "points-only ms", "octomap ms",
               "octomap disc. ms", "voxels"},
              drows);
}

std::string default_rgbd_root() {
  if (const char* env = std::getenv("EDGESCENE_DATA"); env && *env) return std::string(env) + "/rgbd";
  return "../shared/data/rgbd";
}

const CommandRegistrar kRegistrar([](CLI::App& root) {
  CLI::App& bench = group(root, "bench", "side-by-side benchmarks");
  auto* cmd = bench.add_subcommand("map", "semantic voxel map vs traversal floor and OctoMap");
  auto json = std::make_shared<bool>(false);
  auto opts = std::make_shared<bench::MapBenchOptions>();
  opts->rgbd_root = default_rgbd_root();
  opts->progress = progress;
  cmd->add_flag("--json", *json, "one JSON object on stdout");
  cmd->add_option("--reps", opts->reps, "timed repetitions per method (median reported)")->check(CLI::Range(1, 1000));
  cmd->add_option("--rgbd", opts->rgbd_root, "folder with the RGB-D sequences (icl-nuim-slambook, kinect-slambook)");
  cmd->callback([=] {
    nlohmann::json j = bench::bench_map(*opts);
    j["machine"] = {{"cpu", cpu_model()}, {"threads", std::thread::hardware_concurrency()}};
    if (*json)
      print_json(j);
    else
      print_tables(j);
  });
});

}  // namespace
}  // namespace edgescene::apps
