// `edgescene eval pose2sim --data DIR [--json]`: runs the pose backend on the Pose2Sim demo (4 portrait
// cameras with distortion, real OpenPose BODY_25B JSON, 2 people, no GT) and reports what can be
// measured without ground truth: the reprojection error of the fused skeletons in every view, and
// whether the tracker finds as many persons as there are. When the folder holds Pose2Sim's own 3D
// result (`pose-3d/*.trc`), a side-by-side comparison with it (eval/metrics/peer_comparison.hpp).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "apps/command.hpp"
#include "runtime/offline_runner.hpp"
#include "apps/output.hpp"
#include "apps/pose_ablations.hpp"
#include "backend/pose3d/pose_pipeline.hpp"
#include "backend/pose3d/pose_pipeline_options.hpp"
#include "core/calibration_import.hpp"
#include "eval/datasets/openpose_json.hpp"
#include "eval/datasets/pose2sim_result.hpp"
#include "eval/metrics/peer_comparison.hpp"
#include "eval/metrics/reprojection.hpp"
#include "eval/metrics/track_bones.hpp"

namespace edgescene::apps {
using namespace edgescene::runtime;
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct Args {
  std::string data;
  std::string out;
  bool json_out = false;
  PoseAblations ablations;
  double max_reprojection = -1, model_sigma = -1, symmetry_sigma = -1;  // < 0: the default
};

pose3d::PosePipelineOptions pipeline_options(const Args& a) {
  pose3d::PosePipelineOptions o;
  apply_pose_ablations(a.ablations, o);
  if (a.max_reprojection >= 0) o.triangulation.max_reprojection = a.max_reprojection;
  if (a.model_sigma >= 0) o.tracker.body.model_sigma = a.model_sigma;
  if (a.symmetry_sigma >= 0) o.tracker.body.symmetry_sigma = a.symmetry_sigma;
  return o;
}

json bones_json(const std::vector<double>& m) {
  json j = json::object();
  const auto bones = bone_priors();
  for (std::size_t b = 0; b < bones.size() && b < m.size(); ++b)
    j[std::string(joint_name(bones[b].a)) + "-" + joint_name(bones[b].b)] = number_or_null(m[b]);
  return j;
}

// The side-by-side with Pose2Sim's own result, when the folder has it: JSON, and a table on stdout.
json compare_peer(const fs::path& dir, const Rig& rig, const std::vector<std::vector<PoseView>>& frames,
                  const std::vector<std::vector<Person3D>>& ours, bool print) {
  std::vector<eval::PeerPerson> peer;
  for (const fs::path& f : eval::list_trc_files(dir / "pose-3d"))
    peer.push_back({f.stem().string(), eval::pose2sim_trc_persons(eval::read_trc(f))});
  if (peer.empty()) return nullptr;
  const auto cmp = eval::compare_with_peer(rig, frames, ours, peer);
  json j = json::array();
  std::vector<std::vector<std::string>> rows;
  for (const auto& c : cmp) {
    json bones = json::object();
    std::string ours_b, peer_b;
    for (const auto& b : c.bones) {
      bones[b.name] = {{"ours_m", number_or_null(b.ours_m)}, {"peer_m", number_or_null(b.peer_m)}};
      ours_b += (ours_b.empty() ? "" : " ") + fmt(100 * b.ours_m, 1);
      peer_b += (peer_b.empty() ? "" : " ") + fmt(100 * b.peer_m, 1);
    }
    j.push_back({{"peer_person", c.name},
                 {"track", c.track_id},
                 {"frames", c.frames_compared},
                 {"distance_median_m", number_or_null(c.distance_median_m)},
                 {"distance_p90_m", number_or_null(c.distance_p90_m)},
                 {"reprojection_median_px",
                  {{"ours", number_or_null(c.reprojection_median_ours_px)},
                   {"peer", number_or_null(c.reprojection_median_peer_px)}}},
                 {"reprojection_samples", c.reprojection_samples},
                 {"bones", bones}});
    rows.push_back({c.name, c.track_id < 0 ? "—" : "#" + std::to_string(c.track_id), std::to_string(c.frames_compared),
                    fmt(c.distance_median_m * 1000, 0) + " / " + fmt(c.distance_p90_m * 1000, 0),
                    fmt(c.reprojection_median_ours_px, 1), fmt(c.reprojection_median_peer_px, 1), ours_b, peer_b});
  }
  if (print) {
    std::printf(
        "\nSide by side with Pose2Sim's own 3D (pose-3d/*.trc; reprojection over the 2D joints of conf > 0.3 in\n"
        "the views matched to each person; bones in cm:");
    for (const auto& b : eval::compared_bones()) std::printf(" %s", b.name);
    std::printf(")\n");
    print_table({"peer", "track", "frames", "3D dist mm (median / p90)", "reproj px ours", "reproj px Pose2Sim",
                 "bones ours (cm)", "bones Pose2Sim (cm)"},
                rows);
  }
  return j;
}

// One line of --out: the frame's fused persons, joints by name.
json frame_json(std::size_t frame, const std::vector<Person3D>& persons) {
  json out = json::array();
  for (const auto& p : persons) {
    json joints = json::object();
    for (int jn = 0; jn < kNumJoints; ++jn)
      if (p.joints[jn].valid())
        joints[joint_name(jn)] = {p.joints[jn].pos.x(), p.joints[jn].pos.y(), p.joints[jn].pos.z()};
    out.push_back({{"id", p.id}, {"score", p.score}, {"joints", joints}});
  }
  return {{"frame", frame}, {"persons", out}};
}

json reprojection_json(const eval::ReprojectionStats& stats) {
  json reproj = json::object();
  for (int c = 0; c < eval::kNumJointClasses; ++c)
    reproj[joint_class_name(static_cast<JointClass>(c))] = number_or_null(stats.mean_px(static_cast<JointClass>(c)));
  reproj["avg"] = stats.avg_px();
  return reproj;
}

// What the backend made of the frames: fused persons per frame and the reprojection statistics.
struct Pose2SimRun {
  std::vector<std::vector<Person3D>> fused;
  eval::ReprojectionStats stats;
  double mean_ms = 0, median_ms = 0;
  long tracks_born = 0;
};

Pose2SimRun run_frames(const Args& args, const Rig& rig, const std::vector<std::vector<PoseView>>& frames) {
  pose3d::PosePipeline pipeline(rig, pipeline_options(args));
  OfflineRunner runner(pipeline);
  std::ofstream out;
  if (!args.out.empty()) {
    out.open(args.out);
    if (!out) throw std::runtime_error("eval pose2sim: cannot write " + args.out);
  }
  Pose2SimRun run;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const auto r = runner.process(frames[k]);
    run.stats.add(eval::reprojection_error(rig, frames[k], r.fused.persons));
    run.fused.push_back(r.fused.persons);
    if (out) out << frame_json(k, r.fused.persons).dump() << '\n';
    progress("eval pose2sim", static_cast<long>(k + 1), static_cast<long>(frames.size()));
  }
  run.mean_ms = runner.mean_ms();
  run.median_ms = runner.median_ms();
  run.tracks_born = static_cast<long>(pipeline.tracks_born());
  return run;
}

json summary_json(const Pose2SimRun& run) {
  std::map<int, int> frames_per_id, histogram;
  for (const auto& persons : run.fused) {
    ++histogram[static_cast<int>(persons.size())];
    for (const auto& p : persons) ++frames_per_id[p.id];
  }
  json ids = json::object(), hist = json::object(), bodies = json::object();
  for (auto [id, n] : frames_per_id) ids[std::to_string(id)] = n;
  for (auto [n, c] : histogram) hist[std::to_string(n)] = c;
  for (const auto& [id, t] : eval::track_bone_lengths(run.fused))
    bodies[std::to_string(id)] = {
        {"frames", t.frames}, {"height_m", number_or_null(t.stature_m)}, {"bone_lengths_m", bones_json(t.mean_m)}};
  return {{"frames", run.fused.size()},
          {"reprojection_px", reprojection_json(run.stats)},
          {"tracks", frames_per_id.size()},
          {"frames_per_track", ids},
          {"tracks_born", run.tracks_born},
          {"persons_per_frame", hist},
          {"persons_2d", run.stats.persons_2d},
          {"persons_2d_associated", run.stats.associated},
          {"ms_per_frame", run.mean_ms},
          {"median_ms", run.median_ms},
          {"track_bodies", bodies}};
}

// A JSON object keyed by integers, in numeric order (JSON keys sort as text: "10" before "2").
std::vector<std::pair<int, json>> by_number(const json& object) {
  std::vector<std::pair<int, json>> items;
  for (auto& [k, v] : object.items()) items.emplace_back(std::stoi(k), v);
  std::sort(items.begin(), items.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  return items;
}

void print_summary(const json& j, std::size_t cameras) {
  std::printf("Pose2Sim demo: %zu frames, %zu cameras (real OpenPose BODY_25B, 2 participants, no GT)\n",
              j["frames"].get<std::size_t>(), cameras);
  std::vector<std::vector<std::string>> rows;
  for (auto& [k, v] : j["reprojection_px"].items()) rows.push_back({k, v.is_null() ? "—" : fmt(v.get<double>(), 2)});
  print_table({"joint class", "reprojection error (px)"}, rows);
  std::printf("tracks published: %zu (frames each:", j["tracks"].get<std::size_t>());
  for (const auto& [id, n] : by_number(j["frames_per_track"])) std::printf(" #%d=%d", id, n.get<int>());
  std::printf("); persons per frame:");
  for (const auto& [n, c] : by_number(j["persons_per_frame"])) std::printf(" %d×%d", c.get<int>(), n);
  std::printf("; backend %.3f ms/frame (mean)\n", j["ms_per_frame"].get<double>());
  for (const auto& [id, t] : by_number(j["track_bodies"]))
    std::printf("track #%d: estimated height %s m\n", id,
                t["height_m"].is_null() ? "—" : fmt(t["height_m"].get<double>(), 2).c_str());
}

void run(const Args& args) {
  const fs::path dir(args.data);
  const fs::path calib = dir / "calibration" / "Calib_qualisys.toml";
  if (!fs::exists(calib)) throw std::runtime_error("eval pose2sim: no calibration at " + calib.string());
  const Rig rig = import_pose2sim(calib);
  const auto frames = eval::read_pose2sim(dir, rig);
  const Pose2SimRun r = run_frames(args, rig, frames);
  json j = summary_json(r);
  const json peer = compare_peer(dir, rig, frames, r.fused, !args.json_out);
  if (!peer.is_null()) j["pose2sim_comparison"] = peer;
  if (args.json_out)
    print_json(j);
  else
    print_summary(j, rig.size());
}

const CommandRegistrar reg([](CLI::App& root) {
  auto& ev = group(root, "eval", "Evaluate on data sets and in simulation");
  auto args = std::make_shared<Args>();
  CLI::App* c = ev.add_subcommand("pose2sim", "Run the pose backend on the Pose2Sim demo: reprojection error, tracks");
  c->add_option("--data", args->data, "Folder in the shared/data/pose2sim-demo layout")->required();
  c->add_option("--out", args->out, "Write the fused 3D poses (19 named joints, metres), one JSON line per frame");
  c->add_flag("--json", args->json_out, "Print one JSON object with the results on stdout");
  add_pose_ablation_flags(c, args->ablations);
  c->add_option("--max-reprojection", args->max_reprojection,
                "TriangulationOptions::max_reprojection (normalised; ablation)");
  c->add_option("--model-sigma", args->model_sigma, "BodyModelOptions::model_sigma (m; ablation)");
  c->add_option("--symmetry-sigma", args->symmetry_sigma, "BodyModelOptions::symmetry_sigma (m, 0 = off; ablation)");
  c->callback([args] { run(*args); });
});

}  // namespace
}  // namespace edgescene::apps
