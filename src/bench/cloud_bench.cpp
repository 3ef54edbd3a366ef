#include "bench/cloud_bench.hpp"

#include <algorithm>
#include <nlohmann/json.hpp>
#include <thread>

#include "bench/pcl_baseline.hpp"
#include "core/camera.hpp"
#include "core/order_statistics.hpp"
#include "sensor/cloud/semantic_cloud_builder.hpp"
#include "sim/room_depth.hpp"

namespace edgescene::bench {

namespace {

struct BenchInput {
  DepthImage depth;
  Eigen::Matrix3d K;
  Eigen::Isometry3d T;
  sensor::ClassLogits logits;
  sensor::Detections boxes;
};

// Full-resolution logits (the original's DeepLab output is 849×481): 4 on the rendered class.
sensor::ClassLogits rendered_logits(const sim::DepthFrame& f) {
  sensor::ClassLogits L;
  L.width = L.image_width = f.width;
  L.height = L.image_height = f.height;
  L.num_classes = semantic::kNumClasses;
  L.data.assign(std::size_t(L.num_classes) * f.width * f.height, 0.f);
  for (std::size_t i = 0; i < f.label.size(); ++i)
    if (f.label[i] >= 0) L.plane(f.label[i])[i] = 4.f;
  return L;
}

// Boxes: image extent of the table top, the chair seats, the monitor and the person.
sensor::Detections rendered_boxes(const sim::RoomScene& scene, const sim::DepthFrame& f, const Camera& cam) {
  sensor::Detections boxes;
  for (const sim::Box& b : scene.boxes) {
    const bool seat = b.cls == semantic::kChair && b.max.z() - b.min.z() < 0.5;
    const bool top = b.cls == semantic::kTable && b.min.z() > 0.5;
    if (!(seat || top || b.cls == semantic::kComputer || b.cls == semantic::kPerson)) continue;
    Eigen::Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d p(c & 1 ? b.max.x() : b.min.x(), c & 2 ? b.max.y() : b.min.y(),
                              c & 4 ? b.max.z() : b.min.z());
      if (auto px = cam.project(p, 0.1)) lo = lo.cwiseMin(*px), hi = hi.cwiseMax(*px);
    }
    lo = lo.cwiseMax(Eigen::Vector2d::Zero());
    hi = hi.cwiseMin(Eigen::Vector2d(f.width - 1, f.height - 1));
    if (hi.x() <= lo.x() || hi.y() <= lo.y()) continue;
    sensor::Detection d;
    d.box << lo.x(), lo.y(), hi.x(), hi.y();
    d.score = 0.8;
    d.cls = b.cls;
    boxes.push_back(d);
  }
  return boxes;
}

BenchInput make_input() {
  const sim::RoomScene scene = sim::furnished_room();
  BenchInput in;
  in.T = sim::d455_bench_pose();
  const sim::DepthFrame f = sim::render_depth(scene, in.T);
  in.depth = DepthImage(f.width, f.height, 1);
  in.depth.data = f.depth;
  in.K << f.camera.fx, 0, f.camera.cx, 0, f.camera.fy, f.camera.cy, 0, 0, 1;
  in.logits = rendered_logits(f);
  in.boxes = rendered_boxes(scene, f, Camera("bench", CameraKind::kRgbd, {f.width, f.height}, in.K, {}, in.T));
  return in;
}

// Median of each stage over the runs.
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

// PCL's chain on the frame's raw points, max(1, reps/2) runs, beside our filters' medians.
void add_pcl(nlohmann::json& j, const BenchInput& in, int reps, const Progress& progress) {
  j["pcl_ms"] = nullptr;
  j["ratio_pcl"] = nullptr;
  if (!pcl_available()) return;
  const sensor::cloud::DepthPoints raw = sensor::cloud::depth_to_points(in.depth, in.K);
  std::vector<double> pcl_runs;
  std::size_t pcl_points = 0;
  const int runs = std::max(1, reps / 2);
  for (int r = 0; r < runs; ++r) {
    report(progress, "bench cloud: PCL", r, runs);
    const PclFilterRun run = *run_pcl_filters(raw.points);
    pcl_runs.push_back(run.ms);
    pcl_points = run.points_out;
  }
  j["pcl_ms"] = median(pcl_runs);
  j["pcl_points"] = pcl_points;
  j["ratio_pcl"] = median(pcl_runs) / j["filters_ms"].get<double>();
  if (!j["threaded"].is_null())
    j["threaded"]["ratio_pcl"] = median(pcl_runs) / j["threaded"]["filters_ms"].get<double>();
}

}  // namespace

nlohmann::json bench_cloud(const CloudBenchOptions& o) {
  report(o.progress, "bench cloud: render 848x480 room", 0, 1);
  const BenchInput in = make_input();
  report(o.progress, "bench cloud: render 848x480 room", 1, 1);
  sensor::SemanticCloudInput ci;
  ci.depth = &in.depth;
  ci.K = in.K;
  ci.logits = &in.logits;
  ci.detections = &in.boxes;
  ci.T_world_camera = in.T;
  // Single-threaded (the default options) and, unless threads == 1, the threaded chain; alternated run
  // by run so both see the same machine state.
  sensor::SemanticCloudOptions threaded;
  threaded.threads = o.threads;
  const bool both = o.threads != 1;
  std::vector<sensor::SemanticCloudStats> runs, runs_threaded;
  std::size_t fused_points = 0;
  for (int r = 0; r < o.reps; ++r) {
    report(o.progress, "bench cloud: ours", r, o.reps);
    sensor::SemanticCloudStats st;
    fused_points = sensor::build_semantic_cloud(ci, {}, &st).size();
    runs.push_back(st);
    if (both) {
      sensor::build_semantic_cloud(ci, threaded, &st);
      runs_threaded.push_back(st);
    }
  }
  report(o.progress, "bench cloud: ours", o.reps, o.reps);
  const auto& s0 = runs.front();
  nlohmann::json j = stage_medians(runs);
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
  j["reps"] = o.reps;
  add_pcl(j, in, o.reps, o.progress);
  return j;
}

}  // namespace edgescene::bench
