#include "bench/map_sequence_bench.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "backend/map/integrate.hpp"
#include "bench/map_difference.hpp"
#include "bench/octomap_baseline.hpp"
#include "core/order_statistics.hpp"
#include "eval/datasets/rgbd_labels.hpp"
#include "eval/datasets/rgbd_sequence.hpp"

namespace edgescene::bench {

namespace {

struct Posed {
  SemanticCloud cloud;
  Eigen::Isometry3d T;
};

std::vector<Posed> load_sequence(const std::filesystem::path& dir) {
  const eval::RgbdSequence seq = eval::open_rgbd_sequence(dir);
  const Eigen::Vector3d up = eval::estimate_up(seq);
  const double floor_h = eval::estimate_floor_height(seq, up);
  std::vector<Posed> out;
  for (std::size_t i = 0; i < seq.depth_files.size(); ++i)
    out.push_back({eval::rgbd_semantic_cloud(eval::read_depth_image(seq.depth_files[i]), seq.intrinsics,
                                             seq.T_world_camera[i], up, floor_h),
                   seq.T_world_camera[i]});
  return out;
}

enum class Mode { kDefault, kWalks, kExact, kPointsOnly };

// Our map over the whole sequence in one free-space mode: ms per frame, median over reps; the last run's
// map in *keep and its bytes per voxel in *bpv (when given; taken before the copy, which drops spare capacity).
double time_ours(const std::vector<Posed>& frames, Mode mode, int reps, map::VoxelMap* keep, double* bpv = nullptr) {
  std::vector<double> per;
  for (int r = 0; r < reps; ++r) {
    map::VoxelMap m;
    map::IntegrateOptions o;
    o.ray_cast = mode != Mode::kPointsOnly;
    if (mode == Mode::kWalks || mode == Mode::kExact) o.free_space.method = map::FreeSpaceOptions::Method::kWalks;
    o.free_space.shared_prefixes = mode != Mode::kExact;
    map::Integrator integ(o);
    const auto t0 = clock_type::now();
    for (const auto& f : frames) integ.integrate(m, f.cloud, f.T);
    per.push_back(ms_since(t0) / frames.size());
    if (bpv) *bpv = m.bytes_per_voxel();
    if (keep) *keep = m;
  }
  return median(per);
}

// OctoMap at 10 cm over the whole sequence: ms per frame, median over max(1, reps/2) runs; the node count.
double time_octomap(const std::vector<Posed>& frames, bool discretize, int reps, std::size_t* nodes) {
  std::vector<OctoMapCloud> pcs;
  for (const auto& f : frames) pcs.emplace_back(f.cloud, f.T);
  std::vector<double> per;
  for (int r = 0; r < std::max(1, reps / 2); ++r) {
    OctoMapTree tree(0.1);
    const auto t0 = clock_type::now();
    for (const OctoMapCloud& pc : pcs) tree.insert(pc, discretize);
    per.push_back(ms_since(t0) / frames.size());
    if (nodes) *nodes = tree.nodes();
  }
  return median(per);
}

nlohmann::json bench_sequence(const std::string& name, const std::vector<Posed>& frames, int reps) {
  double points = 0;
  for (const auto& f : frames) points += static_cast<double>(f.cloud.size());
  map::VoxelMap fast_map, exact_map;
  std::size_t nodes = 0;
  double bpv = 0;
  nlohmann::json j;
  j["name"] = name;
  j["frames"] = frames.size();
  j["points_per_frame"] = points / std::max<std::size_t>(1, frames.size());
  j["ours_ms"] = time_ours(frames, Mode::kDefault, reps, &fast_map, &bpv);
  j["ours_walks_ms"] = time_ours(frames, Mode::kWalks, reps, nullptr);
  j["ours_exact_ms"] = time_ours(frames, Mode::kExact, reps, &exact_map);
  j["points_only_ms"] = time_ours(frames, Mode::kPointsOnly, reps, nullptr);
  // The default's final map against the full traversal's: voxels present in only one of the two maps,
  // and voxels present in both whose argmax class differs.
  const MapDifference d = compare_maps(exact_map, fast_map);
  j["exact_vs_default"] = {{"voxels_exact", exact_map.size()},
                           {"voxels_default", fast_map.size()},
                           {"only_exact", d.only_a},
                           {"only_default", d.only_b},
                           {"argmax_differs", d.argmax_differs}};
  j["octomap_ms"] = time_octomap(frames, false, reps, &nodes);
  j["octomap_discretize_ms"] = time_octomap(frames, true, reps, nullptr);
  j["ratio_octomap"] = j["octomap_discretize_ms"].get<double>() / j["ours_ms"].get<double>();
  j["voxels"] = fast_map.size();
  j["bytes_per_voxel"] = bpv;
  j["octomap_nodes"] = nodes;
  return j;
}

}  // namespace

const std::vector<std::string>& map_bench_sequences() {
  static const std::vector<std::string> names = {"icl-nuim-slambook", "kinect-slambook"};
  return names;
}

nlohmann::json bench_map_sequences(const std::string& rgbd_root, int reps, const Progress& progress) {
  nlohmann::json ds = nlohmann::json::array();
  for (const std::string& name : map_bench_sequences()) {
    const std::filesystem::path dir = std::filesystem::path(rgbd_root) / name;
    if (!std::filesystem::exists(dir / "pose.txt")) {
      std::fprintf(stderr, "bench map: %s not found, skipped\n", dir.c_str());
      continue;
    }
    report(progress, "bench map: " + name, 0, 1);
    ds.push_back(bench_sequence(name, load_sequence(dir), reps));
    report(progress, "bench map: " + name, 1, 1);
  }
  return ds;
}

}  // namespace edgescene::bench
