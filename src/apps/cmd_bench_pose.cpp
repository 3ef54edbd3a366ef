// `edgescene bench pose [--cameras C --persons P] [--frames N] [--seed S] [--rig ring|panoptic]
// [--motion auto|walker|shelf|mixed] [--json]`: times the whole pose backend step (sync → association →
// triangulation → skeleton → tracking → prediction → feedback) per frame set on a synthetic scene
// (sim/pose_scene.hpp), and checks that the fused output is right (MPJPE against the scene's truth).
//
// Timing: per frame, the wall time (steady_clock) of PosePipeline::push over all of that frame's views
// in arrival (stamp) order; the last push completes the set and runs the backend. Scene generation is
// outside the timed region. One thread, pinned to one core (unless --no-pin).
#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>

#include "apps/command.hpp"
#include "apps/output.hpp"
#include "apps/pose_ablations.hpp"
#include "backend/pose3d/pose_pipeline.hpp"
#include "backend/pose3d/pose_pipeline_options.hpp"
#include "core/calibration_import.hpp"
#include "core/order_statistics.hpp"
#include "eval/metrics/person_distance.hpp"
#include "eval/datasets/shelf_gt.hpp"
#include "sim/pose_scene.hpp"
#include "sim/ring_rig.hpp"

namespace edgescene::apps {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Chen et al., "Cross-View Tracking for Multi-Human 3D Pose Estimation at over 100 FPS", CVPR 2020:
// 154 FPS with 12 cameras, as published (their code is not available to us; we cannot run it).
constexpr double kPeerFps = 154.0;
constexpr int kPeerCameras = 12;
constexpr const char* kPeerName = "Chen et al. CVPR 2020 (cross-view tracking)";
constexpr double kTargetMs = 1.0;  // issue acceptance: ≤ 1 ms median at 20 cameras × 8 persons

struct BenchPoseArgs {
  int cameras = 0, persons = 0;
  int frames = 300;  // per grid point: 16 points × (300 + 30) frames take ≈ 1 min on one core
  int warmup = 30;   // 1 s: tracks confirmed, delay estimates settled, caches warm
  std::uint64_t seed = 1;
  std::string rig = "ring";
  std::string motion = "auto";
  std::string panoptic_calib, shelf_gt;
  double pixel_sigma = sim::DetectionOptions{}.pixel_sigma;
  double miss_probability = sim::DetectionOptions{}.miss_probability;
  double false_positive_rate = sim::DetectionOptions{}.false_positive_rate;
  bool no_pin = false;
  PoseAblations ablations;
  bool json_out = false;
};

// A data file: $EDGESCENE_DATA/rel, else shared/data next to the repository the binary was built in
// (<repo>/build*/src/edgescene → <repo>/../shared/data), else ../shared/data from the working folder.
std::optional<fs::path> find_data(const std::string& rel) {
  std::vector<fs::path> roots;
  if (const char* env = std::getenv("EDGESCENE_DATA"); env && *env) roots.emplace_back(env);
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) roots.push_back(exe.parent_path().parent_path().parent_path().parent_path() / "shared" / "data");
  roots.emplace_back(fs::path("..") / "shared" / "data");
  for (const auto& r : roots)
    if (fs::exists(r / rel)) return r / rel;
  return std::nullopt;
}

std::vector<sim::MotionClip> load_shelf_clips(const fs::path& file) {
  const eval::SkeletonSequence seq = eval::read_skeleton_text(file);
  if (seq.joint_count != eval::kShelfGtJoints)
    throw std::runtime_error("bench pose: " + file.string() + " is not a 15-joint Shelf ground truth");
  std::vector<sim::ShelfGtFrame> frames;
  for (const auto& f : seq.frames) {
    sim::ShelfGtFrame g;
    for (const auto& b : f.bodies) {
      sim::Shelf15 s;
      for (int j = 0; j < eval::kShelfGtJoints; ++j) s[static_cast<std::size_t>(j)] = b.joints.col(j);
      g.actors.push_back(b.id);
      g.poses.push_back(s);
    }
    frames.push_back(std::move(g));
  }
  return sim::clips_from_shelf_gt(frames, 25.0);  // Shelf videos are 25 fps (eval/datasets/paf_grouping.hpp)
}

struct Setup {
  Rig rig;              // all cameras the rig kind offers (ring: made per camera count)
  sim::SceneArea area;  // panoptic: fixed by the full rig
  std::vector<sim::MotionClip> clips;
  double clip_fraction = 0;
  std::string motion;
  std::string rig_name;
};

Setup prepare(const BenchPoseArgs& a) {
  Setup s;
  s.rig_name = a.rig;
  if (a.rig == "panoptic") {
    fs::path calib = a.panoptic_calib;
    if (calib.empty()) {
      const auto found = find_data("panoptic/160906_band1/calibration_160906_band1.json");
      if (!found) throw std::runtime_error("bench pose: Panoptic calibration not found; pass --panoptic-calib FILE");
      calib = *found;
    }
    s.rig = import_panoptic(calib);  // 31 HD cameras, metres, z up
    s.area = sim::estimate_covered_area(s.rig, 3);
  } else if (a.rig != "ring") {
    throw std::runtime_error("bench pose: --rig must be ring or panoptic");
  }
  s.motion = a.motion;
  if (a.motion == "shelf" || a.motion == "mixed" || a.motion == "auto") {
    std::optional<fs::path> gt =
        a.shelf_gt.empty() ? find_data("shelf-dev/gt.txt") : std::optional<fs::path>(a.shelf_gt);
    if (gt && fs::exists(*gt)) {
      s.clips = load_shelf_clips(*gt);
      if (a.motion == "auto") s.motion = "mixed";
    } else if (a.motion == "auto") {
      s.motion = "walker";
    } else {
      throw std::runtime_error("bench pose: Shelf ground truth not found; pass --shelf-gt FILE or --motion walker");
    }
  } else if (a.motion != "walker") {
    throw std::runtime_error("bench pose: --motion must be auto, walker, shelf or mixed");
  }
  s.clip_fraction = s.motion == "shelf" ? 1.0 : s.motion == "mixed" ? 0.5 : 0.0;
  return s;
}

struct Accuracy {
  double error_sum = 0;           // m, over matched GT persons
  double extra_distance_sum = 0;  // m, unmatched fused persons to their nearest GT person
  long matched = 0, gt = 0, fused = 0, extra = 0, frames = 0;
  void add(const Persons3D& truth, const Persons3D& fused_persons) {
    ++frames;
    fused += static_cast<long>(fused_persons.persons.size());
    std::vector<bool> used(fused_persons.persons.size(), false);
    for (const auto& g : truth.persons) {
      ++gt;
      double best = std::numeric_limits<double>::infinity();
      std::size_t bi = 0;
      for (std::size_t i = 0; i < fused_persons.persons.size(); ++i) {
        const double d = eval::coco_mean_distance(g, fused_persons.persons[i]);
        if (d < best) best = d, bi = i;
      }
      if (best < eval::kPersonMatchDistance) {
        error_sum += best;
        ++matched;
        used[bi] = true;
      }
    }
    for (std::size_t i = 0; i < used.size(); ++i) {
      if (used[i]) continue;
      ++extra;  // how far from the nearest true person: a split duplicate (< 1 m) or a ghost elsewhere
      double best = std::numeric_limits<double>::infinity();
      for (const auto& g : truth.persons) best = std::min(best, eval::coco_mean_distance(g, fused_persons.persons[i]));
      if (std::isfinite(best)) extra_distance_sum += best;
    }
  }
};

// The rig and floor area of one measured point: the Panoptic rig's first `cameras`, or a ceiling ring.
std::pair<Rig, sim::SceneArea> point_rig(const Setup& setup, int cameras) {
  if (setup.rig_name != "panoptic") return {sim::make_ceiling_ring_rig(cameras), sim::ceiling_ring_area(cameras)};
  if (cameras > static_cast<int>(setup.rig.size()))
    throw std::runtime_error("bench pose: the Panoptic rig has only " + std::to_string(setup.rig.size()) +
                             " HD cameras");
  return {sim::select_cameras(setup.rig, cameras), setup.area};
}

sim::PoseSceneOptions scene_options(const BenchPoseArgs& a, const Setup& setup, int persons) {
  sim::PoseSceneOptions scene;
  scene.persons = persons;
  scene.seed = a.seed;
  scene.clip_fraction = setup.clip_fraction;
  scene.detection.pixel_sigma = a.pixel_sigma;
  scene.detection.miss_probability = a.miss_probability;
  scene.detection.false_positive_rate = a.false_positive_rate;
  return scene;
}

// What the timed frames of one point add up to.
struct PointTimings {
  std::vector<double> ms;  // whole backend step per frame
  pose3d::StageTimings stage_sum;
  long sets = 0, hypotheses = 0, detections = 0;

  void add(const pose3d::StageTimings& t) {
    stage_sum.sync_ms += t.sync_ms;
    stage_sum.associate_ms += t.associate_ms;
    stage_sum.triangulate_ms += t.triangulate_ms;
    stage_sum.skeleton_ms += t.skeleton_ms;
    stage_sum.track_ms += t.track_ms;
    stage_sum.predict_ms += t.predict_ms;
    stage_sum.feedback_ms += t.feedback_ms;
  }
};

// Pushes one frame's views in stamp order, as they would arrive; returns the fused sets and the time.
std::vector<pose3d::PoseFrameResult> push_frame(pose3d::PosePipeline& pipeline, const sim::SceneFrame& frame,
                                                double& ms) {
  std::vector<const PoseView*> order;
  for (const auto& v : frame.views) order.push_back(&v);
  std::stable_sort(order.begin(), order.end(),
                   [](const PoseView* x, const PoseView* y) { return x->stamp < y->stamp; });
  std::vector<pose3d::PoseFrameResult> results;
  const auto t0 = std::chrono::steady_clock::now();
  for (const PoseView* v : order)
    if (auto r = pipeline.push(*v)) results.push_back(std::move(*r));
  ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return results;
}

json point_json(const BenchPoseArgs& a, const PointTimings& t, const Accuracy& acc, const sim::SceneArea& area,
                long tracks_born, int cameras, int persons) {
  const double n_sets = std::max(1L, t.sets);
  const double median = percentile(t.ms, 0.5);
  double mean = 0;
  for (double x : t.ms) mean += x / static_cast<double>(t.ms.size());
  const auto& stage = t.stage_sum;
  json j = {
      {"cameras", cameras},
      {"persons", persons},
      {"median_ms", median},
      {"p99_ms", percentile(t.ms, 0.99)},
      {"mean_ms", mean},
      {"max_ms", percentile(t.ms, 1.0)},
      {"ms_per_camera", median / cameras},
      {"frames", a.frames},
      {"frame_sets", t.sets},
      {"stages_ms",
       {{"sync", stage.sync_ms / n_sets},
        {"associate", stage.associate_ms / n_sets},
        {"triangulate", stage.triangulate_ms / n_sets},
        {"skeleton", stage.skeleton_ms / n_sets},
        {"track", stage.track_ms / n_sets},
        {"predict", stage.predict_ms / n_sets},
        {"feedback", stage.feedback_ms / n_sets},
        {"total", stage.total_ms() / n_sets}}},
      {"detections_per_frame", static_cast<double>(t.detections) / std::max(1, a.frames)},
      {"hypotheses_per_set", static_cast<double>(t.hypotheses) / n_sets},
      {"mpjpe_mm", acc.matched ? json(1000.0 * acc.error_sum / static_cast<double>(acc.matched)) : json(nullptr)},
      {"recall", acc.gt ? static_cast<double>(acc.matched) / static_cast<double>(acc.gt) : 0.0},
      {"extra_persons_per_set", static_cast<double>(acc.extra) / n_sets},
      {"extra_nearest_gt_m", acc.extra ? json(acc.extra_distance_sum / static_cast<double>(acc.extra)) : json(nullptr)},
      {"tracks_born", tracks_born},
      {"area_m", {2 * area.half_extent.x(), 2 * area.half_extent.y()}}};
  j["ratio_chen2020"] = cameras == kPeerCameras ? json(1000.0 / kPeerFps / median) : json(nullptr);
  return j;
}

json run_point(const BenchPoseArgs& a, const Setup& setup, int cameras, int persons) {
  const auto [rig, area] = point_rig(setup, cameras);
  const sim::PoseScene scene(rig, area, setup.clips, scene_options(a, setup, persons));
  pose3d::PosePipelineOptions pipeline_options;
  apply_pose_ablations(a.ablations, pipeline_options);
  pose3d::PosePipeline pipeline(rig, pipeline_options);

  PointTimings timings;
  timings.ms.reserve(static_cast<std::size_t>(a.frames));
  Accuracy acc;
  const int total = a.warmup + a.frames;
  const std::string label = "bench pose " + std::to_string(cameras) + " cams × " + std::to_string(persons) + " persons";
  for (int k = 0; k < total; ++k) {
    const sim::SceneFrame frame = scene.frame(k);
    double ms = 0;
    const std::vector<pose3d::PoseFrameResult> results = push_frame(pipeline, frame, ms);
    if (k >= a.warmup) {
      timings.ms.push_back(ms);
      for (const auto& v : frame.views) timings.detections += static_cast<long>(v.persons.size());
      for (const auto& r : results) {
        ++timings.sets;
        timings.hypotheses += r.hypotheses;
        timings.add(r.timings);
        acc.add(scene.truth_at(scene.frame_stamp(scene.frame_index(r.stamp))), r.fused);
      }
    }
    progress(label, k + 1, total);
  }
  return point_json(a, timings, acc, area, pipeline.tracks_born(), cameras, persons);
}

bool pin_to_one_core() {
  const int cpu = sched_getcpu();
  if (cpu < 0) return false;
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  return sched_setaffinity(0, sizeof set, &set) == 0;
}

std::vector<std::string> table_row(const json& r) {
  const auto& s = r["stages_ms"];
  return {std::to_string(r["cameras"].get<int>()),
          std::to_string(r["persons"].get<int>()),
          fmt(r["median_ms"].get<double>(), 3),
          fmt(r["p99_ms"].get<double>(), 3),
          fmt(r["ms_per_camera"].get<double>(), 4),
          fmt(s["associate"].get<double>(), 3),
          fmt(s["triangulate"].get<double>(), 3),
          fmt(s["skeleton"].get<double>(), 3),
          fmt(s["track"].get<double>() + s["predict"].get<double>() + s["feedback"].get<double>(), 3),
          r["mpjpe_mm"].is_null() ? "—" : fmt(r["mpjpe_mm"].get<double>(), 1),
          fmt(100 * r["recall"].get<double>(), 1),
          fmt(r["extra_persons_per_set"].get<double>(), 2),
          std::to_string(r["tracks_born"].get<long>())};
}

// Linear-in-cameras check: ms per camera at the fewest vs. the most cameras, per person count.
json linearity_json(const json& runs, const std::vector<int>& cams, const std::vector<int>& pers) {
  json lin = json::array();
  for (int p : pers) {
    const json *lo = nullptr, *hi = nullptr;
    for (const auto& r : runs)
      if (r["persons"] == p) {
        if (r["cameras"] == cams.front()) lo = &r;
        if (r["cameras"] == cams.back()) hi = &r;
      }
    const double a_lo = (*lo)["ms_per_camera"].get<double>(), a_hi = (*hi)["ms_per_camera"].get<double>();
    lin.push_back({{"persons", p},
                   {"cameras_lo", cams.front()},
                   {"cameras_hi", cams.back()},
                   {"ms_per_camera_lo", a_lo},
                   {"ms_per_camera_hi", a_hi},
                   {"ratio", a_hi / a_lo}});
  }
  return lin;
}

void print_text(const BenchPoseArgs& a, const Setup& setup, const json& runs, const json& out) {
  std::vector<std::vector<std::string>> rows;
  for (const auto& r : runs) rows.push_back(table_row(r));
  std::printf("bench pose: whole backend step per frame set, %d frames per point (rig %s, motion %s, σ %.1f px)\n",
              a.frames, setup.rig_name.c_str(), setup.motion.c_str(), a.pixel_sigma);
  print_table({"cams", "persons", "median ms", "p99 ms", "ms/cam", "assoc", "triang", "skeleton", "track+pred+fb",
               "MPJPE mm", "recall %", "extra/set", "tracks"},
              rows);
  for (const auto& r : runs)
    if (r["cameras"] == kPeerCameras)
      std::printf(
          "peer %s: %.2f ms at %d cameras (published, not re-run); ours %.3f ms at %d persons: peer/ours %.2f\n",
          kPeerName, 1000.0 / kPeerFps, kPeerCameras, r["median_ms"].get<double>(), r["persons"].get<int>(),
          r["ratio_chen2020"].get<double>());
  if (out.contains("linearity"))
    for (const auto& l : out["linearity"])
      std::printf(
          "linear in cameras? %d persons: %.4f ms/cam at %d cams, %.4f at %d cams (ratio %.2f; ≤ 1 = no worse)\n",
          l["persons"].get<int>(), l["ms_per_camera_lo"].get<double>(), l["cameras_lo"].get<int>(),
          l["ms_per_camera_hi"].get<double>(), l["cameras_hi"].get<int>(), l["ratio"].get<double>());
  if (out.contains("acceptance"))
    std::printf("acceptance 20 cams × 8 persons: median %.3f ms (target ≤ %.1f ms): %s\n",
                out["acceptance"]["median_ms"].get<double>(), kTargetMs,
                out["acceptance"]["met"].get<bool>() ? "met" : "NOT met");
}

void run(const BenchPoseArgs& a) {
  if (a.frames < 1 || a.warmup < 0) throw std::runtime_error("bench pose: --frames must be ≥ 1, --warmup ≥ 0");
  if (a.cameras < 0 || a.persons < 0) throw std::runtime_error("bench pose: negative --cameras or --persons");
  const Setup setup = prepare(a);
  const bool pinned = !a.no_pin && pin_to_one_core();
  std::vector<int> cams = {5, 12, 20, 31}, pers = {1, 4, 8, 16};
  if (a.cameras > 0) cams = {a.cameras};
  if (a.persons > 0) pers = {a.persons};
  std::fprintf(stderr, "bench pose: rig %s, motion %s, %d warm-up + %d timed frames per point, seed %llu%s\n",
               setup.rig_name.c_str(), setup.motion.c_str(), a.warmup, a.frames,
               static_cast<unsigned long long>(a.seed), pinned ? ", pinned to one core" : "");
  json runs = json::array();
  for (int c : cams)
    for (int p : pers) runs.push_back(run_point(a, setup, c, p));

  const json peer = {{"name", kPeerName},
                     {"cameras", kPeerCameras},
                     {"fps", kPeerFps},
                     {"ms", 1000.0 / kPeerFps},
                     {"source", "published figure (CVPR 2020); their code is not available, not re-run here"}};
  const json common = {{"rig", setup.rig_name},
                       {"motion", setup.motion},
                       {"seed", a.seed},
                       {"warmup_frames", a.warmup},
                       {"pixel_sigma", a.pixel_sigma},
                       {"miss_probability", a.miss_probability},
                       {"false_positive_rate", a.false_positive_rate},
                       {"pinned", pinned},
                       {"peer", peer}};
  json out;
  if (a.cameras > 0 && a.persons > 0) {
    out = runs[0];
    out.update(common);
  } else {
    out = common;
    out["runs"] = runs;
    if (cams.size() > 1) out["linearity"] = linearity_json(runs, cams, pers);
    for (const auto& r : runs)
      if (r["cameras"] == 20 && r["persons"] == 8)
        out["acceptance"] = {{"cameras", 20},
                             {"persons", 8},
                             {"median_ms", r["median_ms"]},
                             {"target_ms", kTargetMs},
                             {"met", r["median_ms"].get<double>() <= kTargetMs}};
  }
  if (a.json_out) {
    print_json(out);
    return;
  }
  print_text(a, setup, runs, out);
}

const CommandRegistrar reg([](CLI::App& root) {
  auto& bench = group(root, "bench", "Benchmarks, side by side with published peers");
  auto a = std::make_shared<BenchPoseArgs>();
  CLI::App* c = bench.add_subcommand("pose", "Time the 3D pose backend per frame set on a synthetic multi-view scene");
  c->add_option("--cameras", a->cameras, "Cameras (default: the grid 5, 12, 20, 31)");
  c->add_option("--persons", a->persons, "Persons (default: the grid 1, 4, 8, 16)");
  c->add_option("--frames", a->frames, "Timed frames per point (default 300, after --warmup)");
  c->add_option("--warmup", a->warmup, "Untimed frames before timing (default 30)");
  c->add_option("--seed", a->seed, "Scene seed (default 1)");
  c->add_option("--rig", a->rig, "ring (ceiling cameras around a room) or panoptic (CMU Panoptic HD geometry)")
      ->check(CLI::IsMember({"ring", "panoptic"}));
  c->add_option("--motion", a->motion, "auto (mixed if the Shelf GT is found, else walker), walker, shelf, mixed")
      ->check(CLI::IsMember({"auto", "walker", "shelf", "mixed"}));
  c->add_option("--panoptic-calib", a->panoptic_calib, "Panoptic calibration JSON (default: from the shared data)");
  c->add_option("--shelf-gt", a->shelf_gt, "Shelf gt.txt for real motion (default: from the shared data)");
  c->add_option("--noise", a->pixel_sigma, "2D keypoint noise σ in px (default 3)");
  c->add_option("--miss", a->miss_probability, "Probability that a visible joint is not reported (default 0.05)");
  c->add_option("--false-positives", a->false_positive_rate, "False persons per view and frame (default 0.02)");
  c->add_flag("--no-pin", a->no_pin, "Do not pin the process to one core");
  add_pose_ablation_flags(c, a->ablations);
  c->add_flag("--json", a->json_out, "Print one JSON object with the results on stdout");
  c->callback([a] { run(*a); });
});

}  // namespace
}  // namespace edgescene::apps
