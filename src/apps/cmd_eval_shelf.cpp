// `edgescene eval shelf --data DIR [--json] [--out FILE]`: runs the pose backend on a folder in the
// shared/data/shelf-dev layout (4DA calibration, BODY_25 detections, optional gt.txt and 4DA's own
// skel_4da.txt) and scores it with the standard Shelf PCP protocol, side by side with 4DA.
#include <cmath>
#include <limits>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "apps/command.hpp"
#include "runtime/offline_runner.hpp"
#include "apps/output.hpp"
#include "apps/pose_ablations.hpp"
#include "backend/pose3d/pose_pipeline.hpp"
#include "backend/pose3d/pose_pipeline_options.hpp"
#include "core/calibration_import.hpp"
#include "eval/datasets/paf_grouping.hpp"
#include "eval/datasets/shelf_gt.hpp"
#include "eval/metrics/id_switches.hpp"
#include "eval/metrics/shelf_pcp.hpp"
#include "eval/metrics/shelf_segments.hpp"

namespace edgescene::apps {
using namespace edgescene::runtime;
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct EvalShelfArgs {
  std::string data;
  std::string out;
  std::string head_rule = "4da";
  bool json_out = false;
  PoseAblations ablations;
  double floor_z = std::numeric_limits<double>::quiet_NaN();
  std::string solver = "tree";
};

json actor_json(const eval::ShelfPcpResult& r, int id) {
  const eval::ActorPcp* a = r.find(id);
  return a && a->frames > 0 ? json(a->pcp()) : json(nullptr);
}

json pcp_json(const eval::ShelfPcpResult& r) {
  return {{"actor1", actor_json(r, 0)},
          {"actor2", actor_json(r, 1)},
          {"actor3", actor_json(r, 2)},
          {"avg", number_or_null(r.average)}};
}

json segments_json(const std::vector<eval::ActorSegments>& all, int id) {
  json out = json::object();
  for (const auto& a : all) {
    if (a.id != id) continue;
    for (int k = 0; k < eval::kShelfSegments; ++k) {
      const eval::SegmentLength& s = a.segments[k];
      out[eval::shelf_segments()[k].name] = {
          {"ours_m", number_or_null(s.ours_m)}, {"gt_m", number_or_null(s.gt_m)}, {"frames", s.frames}};
    }
  }
  return out;
}

json lost_json(const eval::ActorPcp& a) {
  json out = json::array();
  for (const eval::PartScore& l : a.lost)
    out.push_back({{"frame", l.frame},
                   {"part", eval::shelf_part_name(l.part)},
                   {"error_m", number_or_null(l.error_m)},
                   {"limit_m", number_or_null(l.limit_m)}});
  return out;
}

json details_json(const std::vector<eval::PcpFrame>& frames, int id_switches) {
  const eval::ShelfPcpResult r = eval::evaluate_shelf_pcp(frames);
  const auto segments = eval::shelf_segment_lengths(frames);
  json actors = json::array();
  for (const auto& a : r.actors) {
    json groups = json::object();
    for (const auto& g : eval::shelf_part_groups()) groups[g.name] = a.group_pcp(g);
    actors.push_back({{"actor", a.id + 1},
                      {"frames", a.frames},
                      {"matched", a.matched},
                      {"pcp", a.pcp()},
                      {"mpjpe_mm", number_or_null(a.mpjpe_mm())},
                      {"parts", groups},
                      {"segments", segments_json(segments, a.id)},
                      {"lost_parts", lost_json(a)}});
  }
  return {{"pcp", pcp_json(r)}, {"actors", actors}, {"id_switches", id_switches}};
}

int count_switches(const std::vector<eval::PcpFrame>& frames) {
  std::vector<eval::IdFrame> idf;
  for (const auto& f : frames) {
    eval::IdFrame x;
    for (const auto& g : f.gt) x.gt.push_back(eval::id_pose(g));
    for (const auto& p : f.pred) x.pred.push_back(eval::id_pose(p));
    idf.push_back(std::move(x));
  }
  return eval::count_id_switches(idf).switches;
}

pose3d::PosePipelineOptions pipeline_options(const EvalShelfArgs& args) {
  pose3d::PosePipelineOptions options;
  // Shelf's world does not follow the project's floor convention (z = 0; its GT ankles are at about
  // −0.05 m): ground contact only with a floor height given (docs/pose.md "Ground contact").
  options.skeleton.ground_contact = std::isfinite(args.floor_z);
  if (options.skeleton.ground_contact) options.skeleton.floor_z = args.floor_z;
  apply_pose_ablations(args.ablations, options);
  if (args.solver != "tree" && args.solver != "ceres")
    throw std::runtime_error("eval shelf: --skeleton-solver must be tree or ceres");
  options.skeleton.solver =
      args.solver == "ceres" ? pose3d::SkeletonSolver::kCeres : pose3d::SkeletonSolver::kTreeGaussNewton;
  return options;
}

std::vector<std::vector<eval::ShelfPose>> read_poses_if_present(const fs::path& path, eval::HeadRule rule) {
  return fs::exists(path) ? eval::to_shelf14_frames(eval::read_skeleton_text(path), rule)
                          : std::vector<std::vector<eval::ShelfPose>>{};
}

/// One line of --out: the frame's fused Shelf-14 poses.
json frame_json(std::size_t frame, const std::vector<eval::ShelfPose>& poses) {
  json persons = json::array();
  for (const auto& pose : poses) {
    json joints = json::array();
    for (int j = 0; j < eval::kShelfJoints; ++j)
      joints.push_back(pose.valid[j] ? json{pose.joints(0, j), pose.joints(1, j), pose.joints(2, j)} : json(nullptr));
    persons.push_back({{"id", pose.id}, {"shelf14", joints}});
  }
  return {{"frame", frame}, {"persons", persons}};
}

/// Our fused poses and 4DA's shipped ones, each paired with the ground truth of its frame.
struct ScoredFrames {
  std::size_t frames = 0;  ///< frame sets run (with or without ground truth)
  std::vector<eval::PcpFrame> ours, theirs;
};

ScoredFrames run_frames(const EvalShelfArgs& args, const fs::path& dir, const Rig& rig, eval::HeadRule rule,
                        OfflineRunner& runner) {
  std::fprintf(stderr, "eval shelf: %zu cameras, reading detections…\n", rig.size());
  const auto frames = eval::read_fourda_shelf(dir, rig);
  const auto gt = read_poses_if_present(dir / "gt.txt", rule);  // GT has its own head joints; the rule is unused
  const auto fourda = read_poses_if_present(dir / "skel_4da.txt", rule);  // both methods under the same rule
  std::ofstream out;
  if (!args.out.empty()) {
    out.open(args.out);
    if (!out) throw std::runtime_error("eval shelf: cannot write " + args.out);
  }
  ScoredFrames scored;
  scored.frames = frames.size();
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const pose3d::PoseFrameResult r = runner.process(frames[k]);
    std::vector<eval::ShelfPose> pred;
    for (const Person3D& p : r.fused.persons) {
      eval::ShelfPose pose = eval::to_shelf14(p, rule);
      pose.id = p.id;
      pred.push_back(pose);
    }
    if (out) out << frame_json(k, pred).dump() << '\n';
    if (k < gt.size()) {
      scored.ours.push_back({gt[k], pred});
      if (k < fourda.size()) scored.theirs.push_back({gt[k], fourda[k]});
    }
    progress("eval shelf", static_cast<long>(k + 1), static_cast<long>(frames.size()));
  }
  return scored;
}

// "ours / 4DA / GT" in cm, the medians of one segment of one actor.
std::string segment_cell(const json& j, const json& actor, const char* segment) {
  auto cm = [](const json& v) { return v.is_null() ? std::string("—") : fmt(100 * v.get<double>(), 1); };
  const json& s = actor["segments"][segment];
  std::string cell = cm(s["ours_m"]);
  if (j.contains("baseline_4da"))
    for (const auto& b : j["baseline_4da"]["actors"])
      if (b["actor"] == actor["actor"]) cell += " / " + cm(b["segments"][segment]["ours_m"]);
  return cell + " / " + cm(s["gt_m"]);
}

void print_segments(const json& j) {
  if (j["actors"].empty()) return;  // no ground truth
  std::vector<std::string> header = {"segment, median cm"};
  for (const auto& a : j["actors"]) header.push_back("actor " + std::to_string(a["actor"].get<int>()));
  std::vector<std::vector<std::string>> rows;
  for (const auto& seg : eval::shelf_segments()) {
    std::vector<std::string> r = {seg.name};
    for (const auto& a : j["actors"]) r.push_back(segment_cell(j, a, seg.name));
    rows.push_back(r);
  }
  std::printf("\nSegment lengths, ours%s / ground truth (median over the matched frames)\n",
              j.contains("baseline_4da") ? " / 4DA" : "");
  print_table(header, rows);
}

// Sorted frame numbers as ranges: "0–11, 14".
std::string frame_ranges(const std::vector<int>& frames) {
  std::string out;
  for (std::size_t i = 0; i < frames.size();) {
    std::size_t k = i;
    while (k + 1 < frames.size() && frames[k + 1] == frames[k] + 1) ++k;
    if (!out.empty()) out += ", ";
    out += std::to_string(frames[i]) + (k > i ? "–" + std::to_string(frames[k]) : "");
    i = k + 1;
  }
  return out.empty() ? "—" : out;
}

// The frames in which one method lost `part` of `actor` (its "actors" entry of the JSON).
std::vector<int> lost_frames(const json& method, const json& actor, const std::string& part) {
  std::vector<int> frames;
  for (const auto& a : method["actors"])
    if (a["actor"] == actor)
      for (const auto& l : a["lost_parts"])
        if (l["part"] == part) frames.push_back(l["frame"].get<int>());
  return frames;
}

// Per actor and part, the frames each method lost: which frames cost the score.
void print_lost_parts(const json& j) {
  const bool base = j.contains("baseline_4da");
  std::vector<std::vector<std::string>> rows;
  for (const auto& a : j["actors"])
    for (int k = 0; k < eval::kShelfParts; ++k) {
      const std::string part = eval::shelf_part_name(k);
      const auto ours = lost_frames(j, a["actor"], part);
      const auto theirs = base ? lost_frames(j["baseline_4da"], a["actor"], part) : std::vector<int>{};
      if (ours.empty() && theirs.empty()) continue;
      std::vector<std::string> r = {std::to_string(a["actor"].get<int>()), part, frame_ranges(ours)};
      if (base) r.push_back(frame_ranges(theirs));
      rows.push_back(r);
    }
  if (rows.empty()) return;
  std::printf("\nLost parts: the frames in which each part failed\n");
  std::vector<std::string> header = {"actor", "part", "edgescene"};
  if (base) header.push_back("4DA");
  print_table(header, rows);
}

void print_text(const json& j, std::size_t gt_frames, eval::HeadRule rule) {
  auto row = [&](const std::string& name, const json& d) {
    std::vector<std::string> r = {name};
    for (const char* a : {"actor1", "actor2", "actor3", "avg"})
      r.push_back(d["pcp"][a].is_null() ? "—" : fmt(d["pcp"][a].get<double>(), 2));
    std::string mp;
    for (const auto& a : d["actors"]) {
      if (a["actor"].get<int>() > 3) continue;
      if (!mp.empty()) mp += " / ";
      mp += a["mpjpe_mm"].is_null() ? "—" : fmt(a["mpjpe_mm"].get<double>(), 1);
    }
    r.push_back(mp);
    r.push_back(std::to_string(d["id_switches"].get<int>()));
    return r;
  };
  std::vector<std::vector<std::string>> rows = {row("edgescene", j)};
  if (j.contains("baseline_4da")) rows.push_back(row("4D Association (shipped output)", j["baseline_4da"]));
  std::printf("Shelf PCP (%%), %zu frames with GT, head rule %s, average part test α = 0.5\n", gt_frames,
              eval::head_rule_name(rule));
  print_table({"method", "actor 1", "actor 2", "actor 3", "avg", "MPJPE mm (per actor)", "ID switches"}, rows);
  print_lost_parts(j);
  print_segments(j);
  std::printf("backend: %.3f ms per frame set (mean), %.3f ms median, %ld tracks\n", j["ms_per_frame"].get<double>(),
              j["median_ms"].get<double>(), j["tracks"].get<long>());
}

void run(const EvalShelfArgs& args) {
  const fs::path dir(args.data);
  if (!fs::is_directory(dir)) throw std::runtime_error("eval shelf: not a folder: " + args.data);
  const eval::HeadRule rule = args.head_rule == "voxelpose" ? eval::HeadRule::kVoxelPose : eval::HeadRule::kFourDA;
  if (args.head_rule != "4da" && args.head_rule != "voxelpose")
    throw std::runtime_error("eval shelf: --head-rule must be 4da or voxelpose");
  const Rig rig = import_4da(dir / "calibration.json");
  pose3d::PosePipeline pipeline(rig, pipeline_options(args));
  OfflineRunner runner(pipeline);
  const ScoredFrames scored = run_frames(args, dir, rig, rule, runner);
  json j = details_json(scored.ours, count_switches(scored.ours));
  j["frames"] = scored.frames;
  j["gt_frames"] = scored.ours.size();
  j["ms_per_frame"] = runner.mean_ms();
  j["median_ms"] = runner.median_ms();
  j["head_rule"] = eval::head_rule_name(rule);
  j["input"] = "OpenPose BODY_25 bottom-up candidates (4DA package), grouped by greedy PAF parsing";
  j["tracks"] = pipeline.tracks_born();
  if (!scored.theirs.empty()) j["baseline_4da"] = details_json(scored.theirs, count_switches(scored.theirs));
  if (args.json_out)
    print_json(j);
  else
    print_text(j, scored.ours.size(), rule);
}

const CommandRegistrar reg([](CLI::App& root) {
  auto& ev = group(root, "eval", "Evaluate on data sets and in simulation");
  auto args = std::make_shared<EvalShelfArgs>();
  CLI::App* c = ev.add_subcommand("shelf", "Run the pose backend on a Shelf folder and score PCP / MPJPE / IDs");
  c->add_option("--data", args->data, "Folder in the shared/data/shelf-dev layout")->required();
  c->add_option("--out", args->out, "Write the fused Shelf-14 poses, one JSON line per frame");
  c->add_option("--head-rule", args->head_rule,
                "Head joints for Shelf-14, for ours and 4DA alike: 4da (default) or voxelpose");
  add_pose_ablation_flags(c, args->ablations);
  c->add_option("--floor-z", args->floor_z, "World floor height (m): enables the skeleton model's ankle height factor");
  c->add_option("--skeleton-solver", args->solver, "tree (default) or ceres (the reference solver)");
  c->add_flag("--json", args->json_out, "Print one JSON object with the results on stdout");
  c->callback([args] { run(*args); });
});

}  // namespace
}  // namespace edgescene::apps
