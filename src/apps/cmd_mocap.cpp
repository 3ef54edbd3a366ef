// `edgescene mocap --calib FILE --videos DIR|FILE... [--out DIR] [--frames N] [--overlays] [--mcap F] [--foxglove-port
// P [--bind ADDR]] [--json]`: the full system (one SensorNode per camera, BackendNode, feedback) offline on
// synchronised recordings of calibrated cameras; fused 3D skeletons as poses3d.jsonl and one OpenSim TRC per track
// (runtime/mocap_runner.hpp, docs/cameras.md).
#include <cstdio>
#include <nlohmann/json.hpp>

#include "apps/command.hpp"
#include "apps/models_dir.hpp"
#include "apps/output.hpp"
#include "apps/pose_ablations.hpp"
#include "core/rig_io.hpp"
#include "runtime/foxglove_output.hpp"
#include "runtime/live_backend.hpp"
#include "runtime/mcap_output.hpp"
#include "runtime/mocap_runner.hpp"
#include "runtime/video_matching.hpp"
#include "sensor/pose_model.hpp"

namespace edgescene::apps {
namespace {

struct MocapArgs {
  std::string calib, format = "auto", out, models, engine = "auto", mcap, bind = "127.0.0.1", token;
  std::string pose_model = runtime::kMocapPoseModel;
  int foxglove_port = -1;
  std::vector<std::string> videos;
  long frames = 0;
  bool overlays = false, json_out = false;
  PoseAblations ablations;
};

void print_summary(const nlohmann::json& s, const std::string& out) {
  std::printf("%ld frame sets from %zu cameras\n", s["frames"].get<long>(), s["cameras"].size());
  std::vector<std::vector<std::string>> rows;
  for (const auto& t : s["tracks"])
    rows.push_back({"P" + std::to_string(t["id"].get<int>()), std::to_string(t["frames"].get<long>()),
                    std::to_string(t["first_frame"].get<long>()) + "–" + std::to_string(t["last_frame"].get<long>()),
                    t["bone_cv"].is_null() ? "—" : fmt(100 * t["bone_cv"].get<double>(), 1) + " %",
                    fmt(t["max_pelvis_step_m"].get<double>(), 3)});
  print_table({"track", "frames", "span", "bone CV", "max pelvis step (m)"}, rows);
  const auto& r = s["reproj_px"];
  const auto num = [](const nlohmann::json& v, int d) {
    return v.is_null() ? std::string("—") : fmt(v.get<double>(), d);
  };
  std::printf("reprojection %s px median, %s px p90 (%zu joints); bone CV %s %% (longest track)\n",
              num(r["median"], 2).c_str(), num(r["p90"], 2).c_str(), r["samples"].get<std::size_t>(),
              s["bone_cv"].is_null() ? "—" : fmt(100 * s["bone_cv"].get<double>(), 2).c_str());
  const auto& m = s["ms_split"];
  std::printf("%.1f ms per frame set (CNN %.1f, rest of the sensors %.1f, backend %.1f, decoding %.1f, outputs %.1f)\n",
              s["ms_per_frame"].get<double>(), m["cnn"].get<double>(), m["sensor_other"].get<double>(),
              m["backend"].get<double>(), m["decode"].get<double>(), m["outputs"].get<double>());
  if (!out.empty()) std::printf("poses3d.jsonl and %zu TRC files in %s\n", s["trc_files"].size(), out.c_str());
}

void run(const MocapArgs& a) {
  const Rig rig = load_rig(a.calib, a.format == "auto" ? detect_rig_format(a.calib) : parse_rig_format(a.format));
  const runtime::VideoMatch match = runtime::match_videos(rig, runtime::list_videos(a.videos));
  for (const std::string& w : match.warnings) std::fprintf(stderr, "mocap: warning: %s\n", w.c_str());
  runtime::MocapOptions o;
  o.models_dir = models_dir(a.models);
  o.engine.backend = a.engine == "opencv"        ? sensor::EngineBackend::kOpenCv
                     : a.engine == "onnxruntime" ? sensor::EngineBackend::kOnnxRuntime
                                                 : sensor::EngineBackend::kAuto;
  o.pose_model = a.pose_model;
  o.max_frames = a.frames;
  o.out_dir = a.out;
  o.overlays = a.overlays;
  apply_pose_ablations(a.ablations, o.backend.pose);
  o.progress = [](long done, long total) { progress("mocap", done, total); };
  o.warn = [](const std::string& w) { std::fprintf(stderr, "mocap: %s\n", w.c_str()); };
  // MCAP and the live Foxglove server share one encoder on the MCAP output's thread; offline, it waits
  // rather than drops (block), so the file holds every frame set.
  std::unique_ptr<runtime::FoxgloveOutput> foxglove;
  if (a.foxglove_port >= 0) {
    viewer::FoxgloveOptions fo;
    fo.port = a.foxglove_port;
    fo.bind = a.bind;
    fo.token = a.token;
    foxglove = std::make_unique<runtime::FoxgloveOutput>(fo);
    std::fprintf(stderr, "mocap: Foxglove at %s\n", runtime::foxglove_url(a.bind, foxglove->port(), a.token).c_str());
  }
  std::unique_ptr<runtime::McapOutput> mcap;
  if (!a.mcap.empty() || foxglove) {
    runtime::McapOutputOptions mo;
    mo.block = true;
    mcap = std::make_unique<runtime::McapOutput>(a.mcap, match.rig, mo, foxglove.get());
    o.on_view = [&](const PoseView& v) { mcap->on_view(v); };
    o.on_result = [&](const pose3d::PoseFrameResult& r) { mcap->on_result(r); };
  }
  nlohmann::json s = runtime::run_mocap(match.rig, match.videos, o);
  if (mcap) {
    mcap->close();
    if (!a.mcap.empty()) s["mcap"] = mcap->summary();
  }
  if (foxglove) s["foxglove"] = foxglove->summary();
  s["calibration"] = a.calib;
  s["warnings"] = match.warnings;
  if (a.json_out) return print_json(s);
  print_summary(s, a.out);
}

const CommandRegistrar reg([](CLI::App& root) {
  auto a = std::make_shared<MocapArgs>();
  CLI::App* c = root.add_subcommand("mocap",
                                    "Fused 3D skeletons from synchronised videos of calibrated cameras "
                                    "(one sensor per camera, the backend, feedback); TRC for OpenSim");
  c->add_option("--calib", a->calib,
                "Calibration: rig YAML, Qualisys .qca.txt, Pose2Sim TOML, 4DA, VoxelPose, Panoptic")
      ->required();
  c->add_option("--format", a->format, "Calibration format (default: detected)")
      ->check(CLI::IsMember({"auto", "yaml", "4da", "voxelpose", "pose2sim", "panoptic", "qualisys"}));
  c->add_option("--videos", a->videos, "A folder of videos or the video files, named after the cameras (cam01.mp4)")
      ->required();
  c->add_option("--out", a->out, "Write poses3d.jsonl, P<id>.trc (and overlays/) here");
  c->add_option("--frames", a->frames, "At most this many frame sets (default: until the shortest video ends)")
      ->check(CLI::PositiveNumber);
  c->add_flag("--overlays", a->overlays, "With --out: each view with the fused skeletons reprojected, PNG per frame");
  c->add_option("--models", a->models, "Directory of the converted networks (default: third_party/models)");
  c->add_option("--engine", a->engine, "Inference backend: auto, onnxruntime or opencv")
      ->check(CLI::IsMember({"auto", "onnxruntime", "opencv"}));
  c->add_option("--pose-model", a->pose_model,
                std::string("Top-down pose network: ") + "lightning or thunder (default " + runtime::kMocapPoseModel +
                    ", chosen on real video: docs/cameras.md)")
      ->check(CLI::IsMember(sensor::pose_model_names()));
  c->add_option("--mcap", a->mcap,
                "Record the sensors' pose lists and the fused skeletons as MCAP (ROS 2 messages; docs/interop.md)");
  c->add_option("--foxglove-port", a->foxglove_port, runtime::kFoxglovePortHelp)->check(CLI::Range(-1, 65535));
  c->add_option("--bind", a->bind,
                "Address the Foxglove server listens on (default 127.0.0.1; non-loopback needs --viewer-token)");
  c->add_option("--viewer-token", a->token, runtime::kViewerTokenHelp)->envname("EDGESCENE_VIEWER_TOKEN");
  add_pose_ablation_flags(c, a->ablations);
  c->add_flag("--json", a->json_out, "Print one JSON object with the summary on stdout");
  c->callback([a] { run(*a); });
});

}  // namespace
}  // namespace edgescene::apps
