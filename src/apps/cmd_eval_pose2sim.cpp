// `edgescene eval pose2sim --data DIR [--json]`: runs the pose backend on the Pose2Sim demo (4 portrait
// cameras with distortion, real OpenPose BODY_25B JSON, 2 people, no GT) and reports what can be
// measured without ground truth: the reprojection error of the fused skeletons in every view, and
// whether the tracker finds as many persons as there are. When the folder holds Pose2Sim's own 3D
// result (`pose-3d/*.trc`), a side-by-side comparison with it (eval/metrics/peer_comparison.hpp).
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

double or_null_cm(double m) { return m * 100; }

json bones_json(const std::vector<double>& m) {
  json j = json::object();
  const auto bones = bone_priors();
  for (std::size_t b = 0; b < bones.size() && b < m.size(); ++b)
    j[std::string(joint_name(bones[b].a)) + "-" + joint_name(bones[b].b)] =
        std::isnan(m[b]) ? json(nullptr) : json(m[b]);
  return j;
}

json num(double v) { return std::isnan(v) ? json(nullptr) : json(v); }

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
      bones[b.name] = {{"ours_m", num(b.ours_m)}, {"peer_m", num(b.peer_m)}};
      ours_b += (ours_b.empty() ? "" : " ") + fmt(or_null_cm(b.ours_m), 1);
      peer_b += (peer_b.empty() ? "" : " ") + fmt(or_null_cm(b.peer_m), 1);
    }
    j.push_back({{"peer_person", c.name},
                 {"track", c.track_id},
                 {"frames", c.frames_compared},
                 {"distance_median_m", num(c.distance_median_m)},
                 {"distance_p90_m", num(c.distance_p90_m)},
                 {"reprojection_median_px",
                  {{"ours", num(c.reprojection_median_ours_px)}, {"peer", num(c.reprojection_median_peer_px)}}},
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

void run(const Args& args) {
  const fs::path dir(args.data);
  const fs::path calib = dir / "calibration" / "Calib_qualisys.toml";
  if (!fs::exists(calib)) throw std::runtime_error("eval pose2sim: no calibration at " + calib.string());
  const Rig rig = import_pose2sim(calib);
  const auto frames = eval::read_pose2sim(dir, rig);
  pose3d::PosePipeline pipeline(rig, pipeline_options(args));
  std::vector<std::vector<Person3D>> fused;
  eval::ReprojectionStats stats;
  std::map<int, int> frames_per_id;
  std::vector<int> persons_per_frame;
  OfflineRunner runner(pipeline);
  std::ofstream out;
  if (!args.out.empty()) {
    out.open(args.out);
    if (!out) throw std::runtime_error("eval pose2sim: cannot write " + args.out);
  }
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const auto r = runner.process(frames[k]);
    stats.add(eval::reprojection_error(rig, frames[k], r.fused.persons));
    persons_per_frame.push_back(static_cast<int>(r.fused.persons.size()));
    fused.push_back(r.fused.persons);
    for (const auto& p : r.fused.persons) ++frames_per_id[p.id];
    if (out) {
      json persons = json::array();
      for (const auto& p : r.fused.persons) {
        json joints = json::object();
        for (int jn = 0; jn < kNumJoints; ++jn)
          if (p.joints[jn].valid())
            joints[joint_name(jn)] = {p.joints[jn].pos.x(), p.joints[jn].pos.y(), p.joints[jn].pos.z()};
        persons.push_back({{"id", p.id}, {"score", p.score}, {"joints", joints}});
      }
      out << json{{"frame", k}, {"persons", persons}}.dump() << '\n';
    }
    progress("eval pose2sim", static_cast<long>(k + 1), static_cast<long>(frames.size()));
  }
  const double mean_ms = runner.mean_ms();
  json reproj = json::object();
  for (int c = 0; c < eval::kNumJointClasses; ++c) {
    const double v = stats.mean_px(static_cast<JointClass>(c));
    reproj[joint_class_name(static_cast<JointClass>(c))] = std::isnan(v) ? json(nullptr) : json(v);
  }
  reproj["avg"] = stats.avg_px();
  json ids = json::object();
  for (auto [id, n] : frames_per_id) ids[std::to_string(id)] = n;
  std::map<int, int> histogram;
  for (int n : persons_per_frame) ++histogram[n];
  json hist = json::object();
  for (auto [n, c] : histogram) hist[std::to_string(n)] = c;
  json tracks_body = json::object();
  for (const auto& [id, t] : eval::track_bone_lengths(fused))
    tracks_body[std::to_string(id)] = {
        {"frames", t.frames}, {"height_m", num(t.stature_m)}, {"bone_lengths_m", bones_json(t.mean_m)}};
  const json peer = compare_peer(dir, rig, frames, fused, !args.json_out);
  json j = {{"frames", frames.size()},
            {"reprojection_px", reproj},
            {"tracks", frames_per_id.size()},
            {"frames_per_track", ids},
            {"tracks_born", pipeline.tracks_born()},
            {"persons_per_frame", hist},
            {"persons_2d", stats.persons_2d},
            {"persons_2d_associated", stats.associated},
            {"ms_per_frame", mean_ms},
            {"median_ms", runner.median_ms()},
            {"track_bodies", tracks_body}};
  if (!peer.is_null()) j["pose2sim_comparison"] = peer;
  if (args.json_out) {
    print_json(j);
    return;
  }
  std::printf("Pose2Sim demo: %zu frames, %zu cameras (real OpenPose BODY_25B, 2 participants, no GT)\n", frames.size(),
              rig.size());
  std::vector<std::vector<std::string>> rows;
  for (auto& [k, v] : reproj.items()) rows.push_back({k, v.is_null() ? "—" : fmt(v.get<double>(), 2)});
  print_table({"joint class", "reprojection error (px)"}, rows);
  std::printf("tracks published: %zu (frames each:", frames_per_id.size());
  for (auto [id, n] : frames_per_id) std::printf(" #%d=%d", id, n);
  std::printf("); persons per frame:");
  for (auto [n, c] : histogram) std::printf(" %d×%d", c, n);
  std::printf("; backend %.3f ms/frame (mean)\n", mean_ms);
  for (const auto& [id, t] : tracks_body.items())
    std::printf("track #%s: estimated height %s m\n", id.c_str(),
                t["height_m"].is_null() ? "—" : fmt(t["height_m"].get<double>(), 2).c_str());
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
