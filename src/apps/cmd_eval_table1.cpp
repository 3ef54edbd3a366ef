// `edgescene eval table1 [--seed S] [--frames N] [--persons P] [--scene FILE] [--rig FILE] [--json]`:
// paper Table 1 in simulation. The virtual sensor network (sim/virtual_network.hpp) of the hall
// (default: the paper's 12 × 22 m hall, 20 cameras of which 4 RGB-D, 8 persons) runs through the real
// SensorNode and BackendNode in a closed loop (sim/closed_loop.hpp) in four configurations on the same
// frames; reports the reprojection error per joint class, MPJPE vs ground truth, ID switches, the
// semantic map's class accuracy and the per-component time per frame.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>

#include "apps/command.hpp"
#include "apps/output.hpp"
#include "apps/pose_ablations.hpp"
#include "core/rig_io.hpp"
#include "sim/closed_loop.hpp"

namespace edgescene::apps {
namespace {

using nlohmann::json;

struct Args {
  std::uint64_t seed = 1;
  int frames = 1000;
  int persons = 8;
  double delay = 0.1;
  std::string scene, rig, save_rig, trace, person_trace, only_row;
  PoseAblations ablations;
  bool no_person_mask = false, own_localisation = false, no_birth_support = false, no_pelvis_gate = false,
       no_merge_unseen = false, deferred_occlusion = false;
  bool json_out = false;
  double separation = 0.6;
};

sim::VirtualNetworkOptions network_options(const Args& a) {
  sim::VirtualNetworkOptions options;
  options.seed = a.seed;
  options.thermal = false;  // the loop enters at the heatmap stage; thermal images feed only the CNN path
  options.people.persons = a.persons;
  options.people.seed = a.seed;
  options.people.min_separation_m = a.separation;
  options.people.duration_s = a.frames / options.frame_rate + 5;
  return options;
}

/// The loop's options: the ablation flags and the rows to run.
sim::ClosedLoopOptions loop_options(const Args& a) {
  sim::ClosedLoopOptions options;
  options.frames = a.frames;
  options.feedback_delay_s = a.delay;
  options.progress = [](int done, int total) { progress("eval table1", done, total); };
  apply_pose_ablations(a.ablations, options.backend.pose);
  if (a.no_person_mask) options.backend.person_mask.radius = 0;
  if (a.no_birth_support) options.backend.pose.min_birth_support = 0;
  if (a.no_pelvis_gate) options.backend.pose.tracker.min_separation = 0;
  if (a.no_merge_unseen) options.backend.pose.tracker.merge_unseen = false;
  if (a.deferred_occlusion) options.backend.pose.deferred_occlusion = true;
  options.sensor.feedback.localise_on_own_heatmap = a.own_localisation;
  if (!a.only_row.empty()) {
    std::erase_if(options.rows, [&](const sim::LoopRow& r) { return r.name != a.only_row; });
    if (options.rows.empty()) throw std::runtime_error("eval table1: unknown --row '" + a.only_row + "'");
  }
  return options;
}

using File = std::unique_ptr<std::FILE, int (*)(std::FILE*)>;

File open_csv(const std::string& path, const char* header) {
  File file(std::fopen(path.c_str(), "w"), &std::fclose);
  if (!file) throw std::runtime_error("eval table1: cannot write " + path);
  std::fputs(header, file.get());
  return file;
}

/// --trace and --person-trace: CSV lines written by the loop's trace callback.
struct TraceFiles {
  File frames{nullptr, &std::fclose}, persons{nullptr, &std::fclose};
};

void attach_traces(const Args& a, sim::ClosedLoopOptions& options, TraceFiles& files) {
  std::vector<std::string> row_names;
  for (const sim::LoopRow& r : options.rows) row_names.push_back(r.name);
  if (!a.trace.empty()) {
    files.frames = open_csv(a.trace,
                            "row,frame,t,min_gt_distance_m,gt,pred,matched,mpjpe_mm,joints,switches,switches_to_new_id,"
                            "switch_min_distance_m,duplicates\n");
    options.trace = [row_names, f = files.frames.get()](const sim::FrameTrace& t) {
      std::fprintf(f, "%s,%d,%.3f,%.3f,%d,%d,%d,%.1f,%d,%d,%d,%.3f,%d\n", row_names[t.row].c_str(), t.frame, t.t,
                   t.min_gt_distance_m, t.gt, t.pred, t.matched, t.joints ? 1000 * t.err_sum_m / t.joints : 0.0,
                   t.joints, t.switches, t.switches_to_new_id, t.switches ? t.switch_min_distance_m : -1.0,
                   t.duplicates);
    };
  }
  if (a.person_trace.empty()) return;
  files.persons = open_csv(a.person_trace,
                           "row,frame,gt_id,fused_id,mean_err_mm,worst_joint,worst_err_mm,activity,nearest_m,x,y,"
                           "hip_dx_mm,hip_dy_mm,hip_dz_mm,views\n");
  auto frame_trace = std::move(options.trace);
  options.trace = [row_names, frame_trace, f = files.persons.get()](const sim::FrameTrace& t) {
    if (frame_trace) frame_trace(t);
    for (const sim::PersonTrace& p : t.persons)
      std::fprintf(f, "%s,%d,%d,%d,%.1f,%d,%.1f,%d,%.3f,%.3f,%.3f,%.1f,%.1f,%.1f,%d\n", row_names[t.row].c_str(),
                   t.frame, p.gt_id, p.fused_id, p.mean_err_m < 0 ? -1.0 : 1000 * p.mean_err_m, p.worst_joint,
                   1000 * p.worst_err_m, p.activity, p.nearest_m, p.mid_hip.x(), p.mid_hip.y(),
                   1000 * p.mid_hip_error.x(), 1000 * p.mid_hip_error.y(), 1000 * p.mid_hip_error.z(), p.views);
  };
}

constexpr JointClass kClasses[] = {JointClass::kHead,      JointClass::kHips,   JointClass::kKnees, JointClass::kAnkles,
                                   JointClass::kShoulders, JointClass::kElbows, JointClass::kWrists};

json updates_to_clear(const sim::RowResult& r) {
  return r.moved_object_updates_to_clear >= 0 ? json(r.moved_object_updates_to_clear) : json(nullptr);
}

json row_json(const sim::RowResult& r) {
  json reproj = json::object();
  for (JointClass c : kClasses) reproj[joint_class_name(c)] = number_or_null(r.reprojection.mean_px(c));
  reproj["avg"] = number_or_null(r.reprojection.avg_px());
  json mpjpe_class = json::object();
  for (JointClass c : kClasses) mpjpe_class[joint_class_name(c)] = r.mpjpe_class_mm[static_cast<int>(c)];
  return {{"name", r.row.name},
          {"mpjpe_class_mm", mpjpe_class},
          {"median_joint_error_mm", r.median_joint_error_mm},
          {"mpjpe_measured_mm", r.mpjpe_measured_mm},
          {"carried_share", r.carried_share},
          {"mpjpe_seated_mm", r.mpjpe_seated_mm},
          {"mpjpe_not_seated_mm", r.mpjpe_not_seated_mm},
          {"seated_share", r.seated_share},
          {"joints_over_100mm", r.joints_over_100mm},
          {"moved_object_residual", r.moved_object_residual},
          {"moved_object_voxels_before", r.moved_object_voxels_before},
          {"reproj_px", reproj},
          {"mpjpe_mm", r.mpjpe_mm},
          {"id_switches", r.id_switches},
          {"recall", r.recall},
          {"fused_frames", r.results},
          {"persons_2d", r.reprojection.persons_2d},
          {"persons_2d_associated", r.reprojection.associated},
          {"occluded_joints_reported", r.occluded_joints_reported},
          {"readded_persons", r.readded},
          {"map_class_accuracy", r.map.accuracy()},
          {"map_class_accuracy_observed", r.map.observed_accuracy()},
          {"map_voxels", r.map.voxels},
          {"map_phantom_voxels", r.map.phantom},
          {"moved_object_updates_to_clear", updates_to_clear(r)},
          {"ms_per_frame",
           {{"sim", r.ms_per_frame.sim_ms},
            {"sensors", r.ms_per_frame.sensor_ms},
            {"feedback_apply", r.ms_per_frame.feedback_ms},
            {"backend_pose", r.ms_per_frame.pose_ms},
            {"backend_map", r.ms_per_frame.map_ms}}}};
}

json result_json(const Args& a, const sim::ClosedLoopResult& res, std::size_t cameras, double wall_s) {
  json rows = json::array();
  for (const auto& r : res.rows) rows.push_back(row_json(r));
  const auto& last = res.rows.back();
  return {{"rows", rows},
          {"map_class_accuracy", last.map.accuracy()},
          {"map_class_accuracy_observed", last.map.observed_accuracy()},
          {"moved_object", res.moved_object},
          {"moved_object_updates_to_clear", updates_to_clear(last)},
          {"frames", res.frames},
          {"cameras", cameras},
          {"persons", a.persons},
          {"seed", a.seed},
          {"sim_ms_per_frame", res.sim_ms_per_frame},
          {"wall_s", wall_s}};
}

void print_text(const Args& a, const sim::ClosedLoopResult& res, std::size_t cameras, double wall_s) {
  std::printf("Table 1 in simulation: %zu cameras, %d persons, %d frames (seed %llu)\n", cameras, a.persons, res.frames,
              static_cast<unsigned long long>(a.seed));
  std::vector<std::vector<std::string>> table;
  for (const auto& r : res.rows) {
    std::vector<std::string> row{r.row.name};
    for (JointClass c : kClasses) row.push_back(fmt(r.reprojection.mean_px(c), 2));
    row.push_back(fmt(r.reprojection.avg_px(), 2));
    row.push_back(fmt(r.mpjpe_mm, 1));
    row.push_back(std::to_string(r.id_switches));
    row.push_back(fmt(100 * r.recall, 1));
    table.push_back(row);
  }
  print_table({"row", "head", "hips", "knees", "ankles", "shoulders", "elbows", "wrists", "avg px", "MPJPE mm", "ID sw",
               "recall %"},
              table);
  const auto& last = res.rows.back();
  std::printf("map class accuracy (occupied voxels): %.1f %% (observed only: %.1f %%, %ld voxels, %ld phantom)\n",
              last.map.accuracy(), last.map.observed_accuracy(), last.map.voxels, last.map.phantom);
  if (!res.moved_object.empty())
    std::printf("moved object %s (%ld voxels): gone from its old place after %s map updates that saw the move\n",
                res.moved_object.c_str(), last.moved_object_voxels_before,
                last.moved_object_updates_to_clear >= 0 ? std::to_string(last.moved_object_updates_to_clear).c_str()
                                                        : "(not within the run)");
  std::vector<std::vector<std::string>> times;
  for (const auto& r : res.rows)
    times.push_back({r.row.name, fmt(r.ms_per_frame.sim_ms, 1), fmt(r.ms_per_frame.sensor_ms, 1),
                     fmt(r.ms_per_frame.feedback_ms, 2), fmt(r.ms_per_frame.pose_ms, 2),
                     fmt(r.ms_per_frame.map_ms, 2)});
  print_table({"ms per frame", "sim (shared)", "20 sensors", "feedback apply", "backend pose", "backend map"}, times);
  std::printf("wall time %.1f s\n", wall_s);
}

void run(const Args& a) {
  if (a.frames < 1) throw std::runtime_error("eval table1: --frames must be ≥ 1");
  if (a.persons < 0) throw std::runtime_error("eval table1: --persons must be ≥ 0");
  const auto t_start = std::chrono::steady_clock::now();
  sim::HallScene scene = a.scene.empty() ? sim::default_hall() : sim::load_hall_scene(a.scene);
  RigExtras extras;
  Rig rig = a.rig.empty() ? sim::make_hall_rig(scene, {}, &extras) : load_rig_yaml(a.rig, &extras);
  if (!a.save_rig.empty()) save_rig_yaml(rig, a.save_rig, extras);
  sim::VirtualSensorNetwork network(scene, rig, extras, network_options(a));
  sim::ClosedLoopOptions options = loop_options(a);
  TraceFiles traces;
  attach_traces(a, options, traces);
  std::fprintf(stderr, "eval table1: %zu cameras, %d persons, %d frames, seed %llu\n", rig.size(), a.persons, a.frames,
               static_cast<unsigned long long>(a.seed));
  const sim::ClosedLoopResult res = sim::run_closed_loop(network, options);
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  if (a.json_out)
    print_json(result_json(a, res, rig.size(), wall_s));
  else
    print_text(a, res, rig.size(), wall_s);
}

const CommandRegistrar reg([](CLI::App& root) {
  auto& ev = group(root, "eval", "Evaluate on data sets and in simulation");
  auto args = std::make_shared<Args>();
  CLI::App* c = ev.add_subcommand("table1", "Paper Table 1 in simulation: the closed loop with and without feedback");
  c->add_option("--seed", args->seed, "Seed of the people's scripts and the perception noise")->capture_default_str();
  c->add_option("--frames", args->frames, "Frames at 30 Hz")->capture_default_str();
  c->add_option("--persons", args->persons, "Animated persons")->capture_default_str();
  c->add_option("--delay", args->delay, "Feedback pipeline delay (s)")->capture_default_str();
  c->add_option("--scene", args->scene, "Scene file (YAML, docs/simulation.md); default: the embedded hall");
  c->add_option("--rig", args->rig, "Rig file (YAML); default: 20 ceiling cameras generated for the scene");
  c->add_option("--save-rig", args->save_rig, "Write the rig used (YAML, with depth/thermal blocks)");
  c->add_option("--trace", args->trace,
                "Write a CSV line per row and fused frame (MPJPE, ID switches, closest persons)");
  c->add_option("--person-trace", args->person_trace,
                "Write a CSV line per row, fused frame and true person (match, error, worst joint, activity)");
  c->add_flag("--no-person-mask", args->no_person_mask,
              "Keep cloud points inside the fused persons' bodies unless their class is person (ablation; "
              "backend/person_mask.hpp)");
  c->add_flag(
      "--no-birth-support", args->no_birth_support,
      "New tracks need no share of the cameras in view to have seen them (ablation; backend/pose3d/view_support.hpp)");
  add_pose_ablation_flags(c, args->ablations);
  c->add_flag("--deferred-occlusion", args->deferred_occlusion,
              "Occlusion flags computed after each frame set's feedback, for the next one, as backend "
              "--deferred-occlusion does (PosePipelineOptions::deferred_occlusion)");
  c->add_flag("--no-merge-unseen", args->no_merge_unseen,
              "The tracker merges only duplicates seen in the same frame, as the original (ablation; "
              "TrackerOptions::merge_unseen)");
  c->add_flag(
      "--no-pelvis-gate", args->no_pelvis_gate,
      "The tracker assigns by the joint cost alone, as the original (ablation; TrackerOptions::min_separation)");
  c->add_flag("--own-localisation", args->own_localisation,
              "Sensors take feedback joints' positions from their own heatmap, the fused peak only picks the mode "
              "(docs/simulation.md)");
  c->add_option("--row", args->only_row,
                "Run only this row (no_feedback, feedback, feedback_occlusion, feedback_occlusion_depth)");
  c->add_option("--separation", args->separation,
                "People keep their mid-hips this far apart (m; 0 = scripts alone, as before the spacing pass)")
      ->capture_default_str();
  c->add_flag("--json", args->json_out, "Print one JSON object with the results on stdout");
  c->callback([args] { run(*args); });
});

}  // namespace
}  // namespace edgescene::apps
