// `edgescene sensor --input …`: one smart edge sensor on image files, a video, an RGB-D folder, an
// organised RGB-D cloud (.pcd), or a live camera / stream (/dev/videoN, rtsp://, http://, tcp://,
// udp://: reopened with backoff when it drops). The sensor itself is the runtime's
// (runtime/input_sensor.hpp: CNNs, extrinsics, overlays, JSON, PLY; with --backend the networked
// sensor step of runtime/networked_sensor_loop.hpp); `--input sim` runs the simulated sensors
// (apps/sim_sensor_command.hpp). With --backend, stamps are on the system clock: live frames at
// capture; a video is played in real time from --start-at at --speed and frame i is stamped
// start + t_i / speed, so that sensors given the same start pair the same instant at the backend.
#include <algorithm>
#include <nlohmann/json.hpp>

#include "apps/command.hpp"
#include "apps/models_dir.hpp"
#include "apps/output.hpp"
#include "apps/sim_sensor_command.hpp"
#include "runtime/input_sensor.hpp"
#include "runtime/live_backend.hpp"
#include "runtime/realtime.hpp"

namespace edgescene::apps {
using namespace edgescene::runtime;
namespace {

struct SensorArgs {
  std::vector<std::string> inputs;
  std::string out_dir, models, backend_url, engine = "auto", pose_model = sensor::kLivePoseModel;
  int max_frames = 0;          // 0 = all (video: 100; live: until SIGINT/SIGTERM)
  double cloud_period = -1;    // s; < 0: the node's default (1 Hz)
  int skip = 0;                // video frames dropped before the first one processed
  int realtime = 0;            // SCHED_FIFO priority, 0 = off
  int threads = 0;             // inference threads; 0: the engine's default (sensor/inference_engine.hpp)
  std::int64_t start_at = 0;   // video playback: epoch ns of frame 0 (0: now)
  double speed = 1;            // video playback speed factor
  double max_reconnect_s = 0;  // live: give up after a drop this long (0: never)
  bool json_out = false;
  SimSensorArgs sim;  // --input sim: simulated sensors of the shared scene over ZeroMQ
};

io::FrameSourceOptions source_options(const SensorArgs& a) {
  io::FrameSourceOptions options;
  options.max_frames = a.max_frames;
  options.skip = a.skip;
  options.playback.paced = !a.backend_url.empty() || a.start_at != 0 || a.speed != 1;
  options.playback.start_at_ns = a.start_at;
  options.playback.speed = a.speed;
  options.live.max_reconnect_s = a.max_reconnect_s;
  options.live.stop = &stop_requested();
  return options;
}

InputSensorOptions input_sensor_options(const SensorArgs& a) {
  if (a.sim.ids.size() > 1) throw std::runtime_error("sensor: one --id for a real input");
  InputSensorOptions options;
  options.inputs = a.inputs;
  options.source = source_options(a);
  if (!a.sim.ids.empty()) options.id = a.sim.ids[0];
  if (a.sim.rig != "sim" && a.sim.rig.rfind("sim:", 0) != 0)
    options.rig_file = a.sim.rig;  // sim[:C] is the default: no rig
  options.models_dir = models_dir(a.models);
  options.engine.backend = a.engine == "opencv"        ? sensor::EngineBackend::kOpenCv
                           : a.engine == "onnxruntime" ? sensor::EngineBackend::kOnnxRuntime
                                                       : sensor::EngineBackend::kAuto;
  if (a.threads > 0) options.engine.threads = a.threads;
  options.pose_model = a.pose_model;
  options.cloud_period = a.cloud_period;
  options.out_dir = a.out_dir;
  options.networked = !a.backend_url.empty();
  options.link.backend = a.backend_url;
  if (!a.sim.curve_key.empty()) {
    if (a.sim.server_key.empty()) throw std::runtime_error("sensor: --curve-key needs --server-key");
    options.link.sockets.curve =
        net::CurveOptions{net::CurveOptions::Role::kClient, net::load_curve_keys(a.sim.curve_key),
                          net::load_curve_keys(a.sim.server_key).public_key};
  }
  options.progress = [max_frames = a.max_frames](long frame) {
    progress("sensor", frame, max_frames > 0 ? max_frames : 0);
  };
  options.stop = &stop_requested();
  return options;
}

void print_text(const SensorArgs& a, const nlohmann::json& result) {
  std::vector<std::vector<std::string>> rows;
  for (const auto& f : result["poses"])
    rows.push_back({std::to_string(f["index"].get<int>()), f["source"], std::to_string(f["persons"].size()),
                    fmt(f["ms"].get<double>())});
  if (rows.size() > 20) rows.resize(20);
  print_table({"frame", "source", "persons", "ms"}, rows);
  std::printf("%ld frames, %zu persons, %.1f ms per frame%s\n", result["frames"].get<long>(),
              result["persons"].get<std::size_t>(), result["ms_per_frame"].get<double>(),
              a.out_dir.empty() ? "" : (", overlays and poses.json in " + a.out_dir).c_str());
  const auto clouds = result["clouds"].get<std::size_t>(), points = result["cloud_points"].get<std::size_t>();
  if (clouds)
    std::printf(
        "%zu semantic clouds, %zu points, %.1f %% labelled floor%s; extrinsics: %s\n", clouds, points,
        100.0 * double(result["cloud_floor_points"].get<std::size_t>()) / double(std::max<std::size_t>(points, 1)),
        a.out_dir.empty() ? "" : " (cloud_NNNNN.ply, world frame)", result["extrinsics"].get<std::string>().c_str());
  if (result.contains("reconnects"))
    std::printf("stream: %ld reconnects, %.2f s without frames (longest gap %.2f s)\n",
                result["reconnects"].get<long>(), result["gap_s"]["total"].get<double>(),
                result["gap_s"]["max"].get<double>());
}

void run(SensorArgs a) {
  apply_realtime_option(a.realtime, "sensor");
  if (a.inputs.size() == 1 && a.inputs[0] == "sim") {
    if (!a.backend_url.empty()) a.sim.backend = a.backend_url;
    a.sim.json_out = a.json_out;
    return run_sim_sensor_command(a.sim);
  }
  install_stop_signals();
  const InputSensorResult result = run_input_sensor(input_sensor_options(a));
  a.json_out ? print_json(result.summary) : print_text(a, result.summary);
  if (!result.source_error.empty()) throw std::runtime_error("sensor: " + result.source_error);
}

const CommandRegistrar reg([](CLI::App& root) {
  auto a = std::make_shared<SensorArgs>();
  CLI::App* c = root.add_subcommand(
      "sensor", "Run one smart edge sensor on image files, a video, an RGB-D folder or a live camera / stream");
  c->add_option("--input", a->inputs,
                "sim (simulated sensors over ZeroMQ), image file(s), an image folder, a video, an RGB-D folder "
                "(color/, depth/), an organised RGB-D cloud (.pcd), a camera (/dev/videoN) or a stream (rtsp://, "
                "http://, tcp://, udp://)")
      ->required();
  c->add_option("--out", a->out_dir, "Write overlay PNGs and poses.json here");
  c->add_option("--frames", a->max_frames,
                "At most this many frames (default: all; a video: 100; a live input: until SIGINT/SIGTERM)");
  c->add_option("--cloud-period", a->cloud_period,
                "Seconds between semantic clouds (default 1; 0: every frame with depth)")
      ->check(CLI::NonNegativeNumber);
  c->add_option("--skip", a->skip, "Video: start at this frame (the ones before are read and dropped)")
      ->check(CLI::NonNegativeNumber);
  c->add_option("--models", a->models, "Directory of the converted networks (default: third_party/models)");
  c->add_option("--engine", a->engine, "Inference backend: auto, onnxruntime or opencv")
      ->check(CLI::IsMember({"auto", "onnxruntime", "opencv"}));
  c->add_option(
       "--pose-model", a->pose_model,
       "Top-down pose network: lightning (default: fastest) or thunder (more accurate, slower; docs/cameras.md)")
      ->check(CLI::IsMember(sensor::pose_model_names()));
  c->add_option("--backend", a->backend_url,
                "Backend address tcp://HOST:PORT: publish every output, apply the feedback (any input)");
  c->add_option(
      "--id", a->sim.ids,
      "--input sim: camera id(s) to run (default: all of the rig); real input: this sensor's rig id (default sensor)");
  c->add_option("--rig", a->sim.rig,
                "--input sim: sim or sim:C (the simulated hall with 20 or C cameras); real input: a rig file whose "
                "camera --id gives this sensor's intrinsics and extrinsics");
  c->add_option("--persons", a->sim.persons, "--input sim: people in the simulated scene");
  c->add_option("--seed", a->sim.seed, "--input sim: scene seed (the backend's and all sensors' must agree)");
  c->add_option("--duration", a->sim.duration, "--input sim: seconds to run (0: until SIGINT/SIGTERM)");
  c->add_option("--curve-key", a->sim.curve_key, "With --backend: this sensor's CURVE key file");
  c->add_option("--ready-file", a->sim.ready_file,
                "--input sim: create this file once the first pose lists are published");
  c->add_option("--server-key", a->sim.server_key, "With --backend: the backend's public key file");
  c->add_option("--start-at", a->start_at,
                "Video played in real time: system-clock epoch ns of its first frame, the same for every sensor "
                "(default: now; with --backend a video is always played in real time)");
  c->add_option("--speed", a->speed,
                "Video played in real time at this speed factor (default 1; frame i is stamped start + t_i / speed)")
      ->check(CLI::PositiveNumber);
  c->add_option("--max-reconnect-s", a->max_reconnect_s,
                "Live input: give up (exit 1) when a dropped stream stays away this long (default 0: keep trying, "
                "reported on stderr)")
      ->check(CLI::NonNegativeNumber);
  c->add_option("--threads", a->threads, "Inference threads (default 2; 1 when several sensors share a machine)")
      ->check(CLI::PositiveNumber);
  c->add_option("--realtime", a->realtime, kRealtimeHelp);
  c->add_flag("--json", a->json_out, "Print one JSON object with the results on stdout");
  c->callback([a] { run(*a); });
});

}  // namespace
}  // namespace edgescene::apps
