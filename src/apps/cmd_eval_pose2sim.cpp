// `edgescene eval pose2sim --data DIR [--json]`: runs the pose backend on the Pose2Sim demo (4 portrait
// cameras with distortion, real OpenPose BODY_25B JSON, 2 people, no GT) and reports what can be
// measured without ground truth: the reprojection error of the fused skeletons in every view, and
// whether the tracker finds as many persons as there are.
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "apps/command.hpp"
#include "runtime/offline_runner.hpp"
#include "apps/output.hpp"
#include "backend/pose3d/pose_pipeline.hpp"
#include "core/calibration_import.hpp"
#include "eval/datasets/openpose_json.hpp"
#include "eval/metrics/reprojection.hpp"

namespace edgescene::apps {
using namespace edgescene::runtime;
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct Args {
  std::string data;
  std::string out;
  bool json_out = false;
};

void run(const Args& args) {
  const fs::path dir(args.data);
  const fs::path calib = dir / "calibration" / "Calib_qualisys.toml";
  if (!fs::exists(calib)) throw std::runtime_error("eval pose2sim: no calibration at " + calib.string());
  const Rig rig = import_pose2sim(calib);
  const auto frames = eval::read_pose2sim(dir, rig);
  pose3d::PosePipeline pipeline(rig);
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
  const json j = {{"frames", frames.size()},
                  {"reprojection_px", reproj},
                  {"tracks", frames_per_id.size()},
                  {"frames_per_track", ids},
                  {"tracks_born", pipeline.tracks_born()},
                  {"persons_per_frame", hist},
                  {"persons_2d", stats.persons_2d},
                  {"persons_2d_associated", stats.associated},
                  {"ms_per_frame", mean_ms},
                  {"median_ms", runner.median_ms()}};
  if (args.json_out) {
    print_json(j);
    return;
  }
  std::printf("Pose2Sim demo: %zu frames, %zu cameras (real OpenPose BODY_25B, 2 participants, no GT)\n",
              frames.size(), rig.size());
  std::vector<std::vector<std::string>> rows;
  for (auto& [k, v] : reproj.items()) rows.push_back({k, v.is_null() ? "—" : fmt(v.get<double>(), 2)});
  print_table({"joint class", "reprojection error (px)"}, rows);
  std::printf("tracks published: %zu (frames each:", frames_per_id.size());
  for (auto [id, n] : frames_per_id) std::printf(" #%d=%d", id, n);
  std::printf("); persons per frame:");
  for (auto [n, c] : histogram) std::printf(" %d×%d", c, n);
  std::printf("; backend %.3f ms/frame (mean)\n", mean_ms);
}

const CommandRegistrar reg([](CLI::App& root) {
  auto& ev = group(root, "eval", "Evaluate on data sets and in simulation");
  auto args = std::make_shared<Args>();
  CLI::App* c = ev.add_subcommand("pose2sim", "Run the pose backend on the Pose2Sim demo: reprojection error, tracks");
  c->add_option("--data", args->data, "Folder in the shared/data/pose2sim-demo layout")->required();
  c->add_option("--out", args->out, "Write the fused 3D poses (19 named joints, metres), one JSON line per frame");
  c->add_flag("--json", args->json_out, "Print one JSON object with the results on stdout");
  c->callback([args] { run(*args); });
});

}  // namespace
}  // namespace edgescene::apps
