// `edgescene bench cloud`: the sensor's semantic point cloud chain, stage by stage, on one 848×480
// depth frame of the furnished room (sim::render_depth), with 16-class logits from the rendered
// labels and detection boxes of the table, chairs, monitor and person; side by side with PCL's
// VoxelGrid + StatisticalOutlierRemoval on the same points when PCL was found at configure time.
// Our chain runs single-threaded (the headline numbers, like PCL's) and with --threads (default: the
// hardware's), alternating, so that both are measured in the same machine state.
#include <algorithm>
#include <chrono>
#include <fstream>
#include <thread>
#include <nlohmann/json.hpp>

#include "apps/bench_util.hpp"
#include "apps/command.hpp"
#include "apps/output.hpp"
#include "core/camera.hpp"
#include "sensor/cloud/semantic_cloud_builder.hpp"
#include "sim/room_depth.hpp"

#ifdef EDGESCENE_HAVE_PCL
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_types.h>
#endif

namespace edgescene::apps {
namespace {

struct BenchInput {
  DepthImage depth;
  Eigen::Matrix3d K;
  Eigen::Isometry3d T;
  sensor::ClassLogits logits;
  sensor::Detections boxes;
};

BenchInput make_input() {
  const sim::RoomScene scene = sim::furnished_room();
  BenchInput in;
  in.T = sim::d455_bench_pose();
  const sim::DepthFrame f = sim::render_depth(scene, in.T);
  in.depth = DepthImage(f.width, f.height, 1);
  in.depth.data = f.depth;
  in.K << f.camera.fx, 0, f.camera.cx, 0, f.camera.fy, f.camera.cy, 0, 0, 1;
  // Full-resolution logits (the original's DeepLab output is 849×481): 4 on the rendered class.
  auto& L = in.logits;
  L.width = L.image_width = f.width;
  L.height = L.image_height = f.height;
  L.num_classes = semantic::kNumClasses;
  L.data.assign(std::size_t(L.num_classes) * f.width * f.height, 0.f);
  for (std::size_t i = 0; i < f.label.size(); ++i)
    if (f.label[i] >= 0) L.plane(f.label[i])[i] = 4.f;
  // Boxes: image extent of the table top, the chair seats, the monitor and the person.
  const Camera cam("bench", CameraKind::kRgbd, {f.width, f.height}, in.K, {}, in.T);
  for (const sim::Box& b : scene.boxes) {
    const bool seat = b.cls == semantic::kChair && b.max.z() - b.min.z() < 0.5;
    const bool top = b.cls == semantic::kTable && b.min.z() > 0.5;
    if (!(seat || top || b.cls == semantic::kComputer || b.cls == semantic::kPerson)) continue;
    Eigen::Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d p(c & 1 ? b.max.x() : b.min.x(), c & 2 ? b.max.y() : b.min.y(), c & 4 ? b.max.z() : b.min.z());
      if (auto px = cam.project(p, 0.1)) lo = lo.cwiseMin(*px), hi = hi.cwiseMax(*px);
    }
    lo = lo.cwiseMax(Eigen::Vector2d::Zero());
    hi = hi.cwiseMin(Eigen::Vector2d(f.width - 1, f.height - 1));
    if (hi.x() <= lo.x() || hi.y() <= lo.y()) continue;
    sensor::Detection d;
    d.box << lo.x(), lo.y(), hi.x(), hi.y();
    d.score = 0.8;
    d.cls = b.cls;
    in.boxes.push_back(d);
  }
  return in;
}

#ifdef EDGESCENE_HAVE_PCL
// PCL's chain on the same points: VoxelGrid (5 cm) then StatisticalOutlierRemoval (9 other neighbours, 0.5σ).
double run_pcl(const std::vector<Eigen::Vector3f>& pts, std::size_t* out_points) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  cloud->reserve(pts.size());
  for (const auto& p : pts) cloud->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  const auto t0 = clock_type::now();
  pcl::PointCloud<pcl::PointXYZ>::Ptr voxels(new pcl::PointCloud<pcl::PointXYZ>);
  pcl::VoxelGrid<pcl::PointXYZ> vg;
  vg.setInputCloud(cloud);
  vg.setLeafSize(0.05f, 0.05f, 0.05f);
  vg.filter(*voxels);
  pcl::PointCloud<pcl::PointXYZ> kept;
  pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor;
  sor.setInputCloud(voxels);
  sor.setMeanK(9);
  sor.setStddevMulThresh(0.5);
  sor.filter(kept);
  const double ms = ms_since(t0);
  *out_points = kept.size();
  return ms;
}
#endif

// Median of each stage over the runs, as the JSON object the bench reports.
nlohmann::json stage_medians(const std::vector<sensor::SemanticCloudStats>& runs) {
  auto med = [&](double sensor::SemanticCloudStats::*m) {
    std::vector<double> v;
    for (const auto& s : runs) v.push_back(s.*m);
    return median(v);
  };
  nlohmann::json j;
  j["total_ms"] = med(&sensor::SemanticCloudStats::total_ms);
  j["stages"] = {{"depth_to_points", med(&sensor::SemanticCloudStats::points_ms)},
                 {"voxel_filter", med(&sensor::SemanticCloudStats::voxel_ms)},
                 {"outlier_removal", med(&sensor::SemanticCloudStats::outlier_ms)},
                 {"logit_projection", med(&sensor::SemanticCloudStats::project_ms)},
                 {"ground_plane", med(&sensor::SemanticCloudStats::ground_ms)},
                 {"detection_fusion", med(&sensor::SemanticCloudStats::fusion_ms)}};
  j["filters_ms"] = med(&sensor::SemanticCloudStats::voxel_ms) + med(&sensor::SemanticCloudStats::outlier_ms);
  return j;
}

void run_bench(int reps, bool json, int threads) {
  progress("bench cloud: render 848x480 room", 0, 1);
  const BenchInput in = make_input();
  progress("bench cloud: render 848x480 room", 1, 1);
  sensor::SemanticCloudInput ci;
  ci.depth = &in.depth;
  ci.K = in.K;
  ci.logits = &in.logits;
  ci.detections = &in.boxes;
  ci.T_world_camera = in.T;
  // Single-threaded (the default options, comparable with PCL's single-threaded chain) and, unless
  // --threads 1, the threaded chain; alternated rep by rep so both see the same machine state.
  sensor::SemanticCloudOptions threaded;
  threaded.threads = threads;
  const bool both = threads != 1;
  std::vector<sensor::SemanticCloudStats> runs, runs_threaded;
  std::size_t fused_points = 0;
  for (int r = 0; r < reps; ++r) {
    progress("bench cloud: ours", r, reps);
    sensor::SemanticCloudStats st;
    const SemanticCloud c = sensor::build_semantic_cloud(ci, {}, &st);
    fused_points = c.size();
    runs.push_back(st);
    if (both) {
      sensor::build_semantic_cloud(ci, threaded, &st);
      runs_threaded.push_back(st);
    }
  }
  progress("bench cloud: ours", reps, reps);
  const auto& s0 = runs.front();
  nlohmann::json j = stage_medians(runs);
  const double shared_ms = j["filters_ms"].get<double>();
  j["threads"] = 1;
  j["threaded"] = nullptr;
  if (both) {
    j["threaded"] = stage_medians(runs_threaded);
    j["threaded"]["threads"] = runs_threaded.front().threads;
  }
  j["hardware_threads"] = std::thread::hardware_concurrency();
  j["pixels"] = s0.pixels;
  j["points"] = s0.points;
  j["voxels"] = s0.voxels;
  j["inliers"] = s0.inliers;
  j["floor_points"] = s0.floor;
  j["fused_points"] = s0.fused;
  j["cleared_points"] = s0.cleared;
  j["boxes"] = in.boxes.size();
  j["output_points"] = fused_points;
  j["reps"] = reps;
  j["pcl_ms"] = nullptr;
  j["ratio_pcl"] = nullptr;
#ifdef EDGESCENE_HAVE_PCL
  {
    const sensor::cloud::DepthPoints raw = sensor::cloud::depth_to_points(in.depth, in.K);
    std::vector<double> pcl_runs;
    std::size_t pcl_points = 0;
    for (int r = 0; r < std::max(1, reps / 2); ++r) {
      progress("bench cloud: PCL", r, std::max(1, reps / 2));
      pcl_runs.push_back(run_pcl(raw.points, &pcl_points));
    }
    j["pcl_ms"] = median(pcl_runs);
    j["pcl_points"] = pcl_points;
    j["ratio_pcl"] = median(pcl_runs) / shared_ms;
    if (both) j["threaded"]["ratio_pcl"] = median(pcl_runs) / j["threaded"]["filters_ms"].get<double>();
  }
#endif
  if (json) {
    print_json(j);
    return;
  }
  const bool t = both;
  std::vector<std::vector<std::string>> rows;
  auto cell = [&](const nlohmann::json& v) { return fmt(v.get<double>(), 3); };
  for (const auto& [name, v] : j["stages"].items())
    rows.push_back({name, cell(v), t ? cell(j["threaded"]["stages"][name]) : "-"});
  rows.push_back({"total", cell(j["total_ms"]), t ? cell(j["threaded"]["total_ms"]) : "-"});
  rows.push_back({"voxel + outlier (ours)", fmt(shared_ms, 3), t ? cell(j["threaded"]["filters_ms"]) : "-"});
  rows.push_back({"voxel + outlier (PCL)", j["pcl_ms"].is_null() ? "not built" : fmt(j["pcl_ms"].get<double>(), 3), "-"});
  const std::string threaded_head =
      t ? "median ms, " + std::to_string(j["threaded"]["threads"].get<int>()) + " threads" : "threaded (not run)";
  print_table({"stage", "median ms, 1 thread", threaded_head}, rows);
}

const CommandRegistrar kRegistrar([](CLI::App& root) {
  CLI::App& bench = group(root, "bench", "side-by-side benchmarks");
  auto* cmd = bench.add_subcommand("cloud", "semantic point cloud chain, stage by stage, vs PCL VoxelGrid + SOR");
  auto json = std::make_shared<bool>(false);
  auto reps = std::make_shared<int>(20);
  auto threads = std::make_shared<int>(0);
  cmd->add_flag("--json", *json, "one JSON object on stdout");
  cmd->add_option("--reps", *reps, "timed repetitions (median reported)")->check(CLI::Range(1, 1000));
  cmd->add_option("--threads", *threads,
                  "threads of the threaded run beside the single-threaded one (0 = hardware threads, 1 = only "
                  "the single-threaded run)")
      ->check(CLI::Range(0, 256));
  cmd->callback([=] { run_bench(*reps, *json, *threads); });
});

}  // namespace
}  // namespace edgescene::apps
