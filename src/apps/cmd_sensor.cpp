// `edgescene sensor --input …`: one smart edge sensor (SensorNode: CenterNet at ~1 Hz + keypoint-
// tracked crops, batched MoveNet, decoding, 2.5D keypoints when there is depth) on image files, a
// video, an RGB-D folder, an organised RGB-D cloud (.pcd), or a live camera / stream (/dev/videoN,
// rtsp://, http://, tcp://, udp://: reopened with backoff when it drops; io/frame_source.hpp).
// Writes the 2.5D poses as JSON, overlay PNGs and, with depth, the semantic clouds as PLY in the world
// frame. Extrinsics, in this order: the camera of --rig FILE --id ID; a posed RGB-D folder's poses
// after the one-time floor calibration; else the floor of the first depth frame by RANSAC (z up).
// With --backend tcp://HOST:PORT every output also goes to a backend over the net layer (net/sensor_link)
// and the feedback received is applied to the following frames. Stamps are then on the system clock:
// live frames at capture; a video is played in real time from --start-at at --speed and frame i is
// stamped start + t_i / speed, so that sensors given the same start pair the same instant at the backend.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "apps/command.hpp"
#include "apps/models_dir.hpp"
#include "apps/output.hpp"
#include "apps/sim_sensor_command.hpp"
#include "core/rig_io.hpp"
#include "core/semantic_classes.hpp"
#include "core/skeleton.hpp"
#include "eval/datasets/pointcloud_io.hpp"
#include "io/frame_source.hpp"
#include "io/pose2d_overlay.hpp"
#include "net/sensor_link.hpp"
#include "runtime/live_backend.hpp"
#include "runtime/realtime.hpp"
#include "sensor/centernet_detector.hpp"
#include "sensor/cloud/ground_plane.hpp"
#include "sensor/movenet_pose.hpp"
#include "sensor/pose_model.hpp"
#include "sensor/sensor_node.hpp"
#include "sensor/sensor_node_options.hpp"

namespace edgescene::apps {
using namespace edgescene::runtime;
namespace {

namespace fs = std::filesystem;

struct SensorArgs {
  std::vector<std::string> inputs;
  std::string out_dir, models, backend_url, engine = "auto", pose_model = sensor::kLivePoseModel;
  int max_frames = 0;  // 0 = all (video: 100; live: until SIGINT/SIGTERM)
  double cloud_period = -1;  // s; < 0: the node's default (1 Hz)
  int skip = 0;        // video frames dropped before the first one processed
  int realtime = 0;    // SCHED_FIFO priority, 0 = off
  int threads = 0;     // inference threads; 0: the engine's default (sensor/inference_engine.hpp)
  std::int64_t start_at = 0;  // video playback: epoch ns of frame 0 (0: now)
  double speed = 1;           // video playback speed factor
  double max_reconnect_s = 0; // live: give up after a drop this long (0: never)
  bool json_out = false;
  SimSensorArgs sim;   // --input sim: simulated sensors of the shared scene over ZeroMQ
};

/// Per-frame entries kept for the summary of a live input (it may run for days).
constexpr std::size_t kMaxLiveFrameEntries = 1000;

nlohmann::json to_json(const PoseView& view) {
  nlohmann::json persons = nlohmann::json::array();
  for (const Person2D& p : view.persons) {
    nlohmann::json kps = nlohmann::json::array();
    for (int j = 0; j < kNumCocoJoints; ++j) {
      const auto& k = p.keypoints[j];
      kps.push_back({{"name", joint_name(j)}, {"x", k.px.x()}, {"y", k.px.y()}, {"conf", k.conf},
                     {"cov", {k.cov(0, 0), k.cov(0, 1), k.cov(1, 1)}}, {"depth", k.depth},
                     {"depth_sigma", k.depth_sigma}, {"occluded", k.occluded}});
    }
    persons.push_back({{"score", p.score}, {"box", {p.box[0], p.box[1], p.box[2], p.box[3]}}, {"track_id", p.track_id},
                       {"keypoints", kps}});
  }
  return persons;
}

struct CloudSummary {
  std::size_t points = 0, floor = 0;
};

/// Counts the cloud's floor-labelled points and, when `path` is set, writes it as PLY in the world
/// frame (colour = argmax class, label, its probability).
CloudSummary summarise_and_write(const SemanticCloud& c, const Eigen::Isometry3d& T_world_camera, const fs::path& path) {
  CloudSummary s;
  eval::PointCloudData ply;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const auto probs = c.class_probs(i);
    const int cls = int(std::max_element(probs.begin(), probs.end()) - probs.begin());
    ++s.points, s.floor += cls == semantic::kFloor;
    if (path.empty()) continue;
    ply.points.push_back((T_world_camera * c.points[i].cast<double>()).cast<float>());
    const semantic::Rgb rgb = semantic::class_color(cls);
    ply.colors.push_back({rgb.r, rgb.g, rgb.b});
    ply.labels.push_back(cls);
    ply.probs.push_back(probs[cls]);
  }
  if (!path.empty()) eval::write_ply(path, ply);
  return s;
}


io::FrameSourceOptions source_options(const SensorArgs& a) {
  io::FrameSourceOptions o;
  o.max_frames = a.max_frames;
  o.skip = a.skip;
  o.playback.paced = !a.backend_url.empty() || a.start_at != 0 || a.speed != 1;
  o.playback.start_at_ns = a.start_at;
  o.playback.speed = a.speed;
  o.live.max_reconnect_s = a.max_reconnect_s;
  o.live.stop = &stop_requested();
  return o;
}

/// This sensor's camera: the input's size and intrinsics, the rig's calibration when given, else the
/// source's per-frame poses, else the floor of the first depth frame.
Camera make_camera(const SensorArgs& a, const io::FrameSource& src, const io::SourceFrame& first, std::string* extrinsics,
                   bool* per_frame_pose) {
  const int w = first.rgb.width, h = first.rgb.height;
  Eigen::Matrix3d K = src.calibration().K;
  if (K(0, 0) == 0) K << w, 0, 0.5 * w, 0, w, 0.5 * h, 0, 0, 1;  // uncalibrated stills: ~53° field of view
  *extrinsics = src.calibration().extrinsics;
  if (a.sim.ids.size() > 1) throw std::runtime_error("sensor: one --id for a real input");
  const std::string id = a.sim.ids.empty() ? "sensor" : a.sim.ids[0];
  Camera camera(id, first.depth.empty() ? CameraKind::kRgb : CameraKind::kRgbd, {w, h}, K, {}, Eigen::Isometry3d::Identity());
  bool have_pose = first.T_world_camera.has_value();
  const bool from_rig = a.sim.rig != "sim" && a.sim.rig.rfind("sim:", 0) != 0;
  *per_frame_pose = have_pose && !from_rig;  // the rig's mounting wins
  if (from_rig) {  // a deployment's rig file: this sensor's calibration
    const Rig rig = load_rig(a.sim.rig);
    const Camera* c = rig.find(id);
    if (!c) throw std::runtime_error("sensor: camera '" + id + "' is not in the rig " + a.sim.rig + " (give --id)");
    if (c->image_size != Eigen::Vector2i(w, h))
      throw std::runtime_error("sensor: the rig's camera '" + id + "' is " + std::to_string(c->image_size.x()) + "x" +
                               std::to_string(c->image_size.y()) + ", the input " + std::to_string(w) + "x" + std::to_string(h));
    camera = Camera(id, camera.kind, c->image_size, c->K(), c->distortion, c->T_world_camera());
    *extrinsics = "rig " + a.sim.rig;
    have_pose = true;
  } else if (!have_pose && !first.depth.empty()) {
    // No calibration: the floor of the first depth frame (RANSAC) gives up and height; yaw is arbitrary.
    if (const auto ground = sensor::cloud::floor_from_depth(first.depth, K)) {
      camera.set_T_world_camera(sensor::cloud::T_world_camera_from_ground(*ground));
      *extrinsics = "RANSAC floor of " + first.label + " (camera " + fmt(ground->d) + " m above it)";
      have_pose = true;
    } else {
      *extrinsics = "none (no floor found in " + first.label + ")";
    }
  }
  if (!have_pose && !first.depth.empty())
    std::fprintf(stderr, "sensor: no extrinsics and no floor in view: the clouds' floor / wall labels are not meaningful\n");
  if (*per_frame_pose) camera.set_T_world_camera(*first.T_world_camera);
  return camera;
}

sensor::SensorNode make_node(const SensorArgs& a, const Camera& camera) {
  const std::string dir = models_dir(a.models);
  sensor::EngineOptions engine;
  engine.backend = a.engine == "opencv" ? sensor::EngineBackend::kOpenCv
                   : a.engine == "onnxruntime" ? sensor::EngineBackend::kOnnxRuntime : sensor::EngineBackend::kAuto;
  if (a.threads > 0) engine.threads = a.threads;
  sensor::SensorModels models;
  sensor::CenterNetOptions det;
  det.model = sensor::model_file(dir, "centernet", engine.backend);
  det.engine = engine;
  models.detector = std::make_unique<sensor::CenterNetDetector>(det);
  models.pose = std::make_unique<sensor::MoveNetPose>(sensor::movenet_options(dir, a.pose_model, engine));
  sensor::SensorNodeOptions options;
  if (a.cloud_period >= 0) options.cloud_period = a.cloud_period;
  // The detector's ~1 Hz is of the recording's time: a video played at --speed F is stamped t / F, so
  // the period in stamps is 1 / F s (the same frames as `mocap`, which stamps t itself).
  options.detector_period /= a.speed;
  return sensor::SensorNode(camera, options, std::move(models));
}

/// The sensor's side of the network: outputs out, feedback in (applied to the node on arrival).
struct BackendConnection {
  std::unique_ptr<net::Context> ctx;
  std::unique_ptr<net::SensorLink> link;
  BackendConnection(const SensorArgs& a, const std::string& id) {
    net::SensorLinkOptions lo;
    lo.backend = a.backend_url;
    if (!a.sim.curve_key.empty()) {
      if (a.sim.server_key.empty()) throw std::runtime_error("sensor: --curve-key needs --server-key");
      lo.sockets.curve = net::CurveOptions{net::CurveOptions::Role::kClient, net::load_curve_keys(a.sim.curve_key),
                                           net::load_curve_keys(a.sim.server_key).public_key};
    }
    ctx = std::make_unique<net::Context>();
    link = std::make_unique<net::SensorLink>(*ctx, id, lo);
  }
  void take_feedback(sensor::SensorNode& node, int timeout_ms) {
    while (auto fb = link->poll_feedback(timeout_ms)) node.apply(*fb, io::system_now_ns()), timeout_ms = 0;
  }
  void send(sensor::SensorOutput& o) {
    if (o.poses.feedback_delay < 0) o.poses.feedback_delay = link->last_round_trip();
    link->send(o.poses);
    if (o.cloud) link->send(*o.cloud);
  }
};

struct Totals {
  long frames = 0;
  double ms = 0;
  std::size_t persons = 0, clouds = 0, cloud_points = 0, cloud_floor = 0;
  nlohmann::json entries = nlohmann::json::array();
};

/// One frame through the node (and the network), its entry in the summary and its files in --out.
void process_frame(const SensorArgs& a, io::SourceFrame& in, bool restamp, sensor::SensorNode& node, BackendConnection* net,
                   Totals& t, bool keep_entry) {
  const long i = t.frames++;
  sensor::SensorFrame f;
  f.camera_id = node.camera().id;
  f.stamp = restamp ? io::system_now_ns() : in.stamp;
  if (net) net->take_feedback(node, 0);
  f.rgb = std::move(in.rgb);
  if (in.depth.width == f.rgb.width && in.depth.height == f.rgb.height) f.depth = std::move(in.depth);
  sensor::SensorOutput o = node.process(f);
  if (net) net->send(o);
  const double ms = o.timings.detect_ms + o.timings.pose_ms + o.timings.fusion_ms + o.timings.depth_ms;
  t.ms += ms;
  t.persons += o.poses.persons.size();
  nlohmann::json entry{{"index", i}, {"source", in.label}, {"stamp", f.stamp}, {"ms", ms}, {"detect_ms", o.timings.detect_ms},
                       {"pose_ms", o.timings.pose_ms}, {"persons", to_json(o.poses)}};
  char name[32];
  if (o.cloud) {
    std::snprintf(name, sizeof name, "cloud_%05ld.ply", i);
    const CloudSummary cs = summarise_and_write(*o.cloud, node.camera().T_world_camera(),
                                                a.out_dir.empty() ? fs::path() : fs::path(a.out_dir) / name);
    ++t.clouds, t.cloud_points += cs.points, t.cloud_floor += cs.floor;
    entry["cloud"] = {{"points", cs.points}, {"floor_points", cs.floor}, {"segment_ms", o.timings.segment_ms},
                      {"cloud_ms", o.timings.cloud_ms}, {"file", a.out_dir.empty() ? "" : name}};
  }
  if (!a.out_dir.empty()) {
    std::snprintf(name, sizeof name, "overlay_%05ld.png", i);
    io::write_pose_overlay(f.rgb, o.poses, fs::path(a.out_dir) / name);
  }
  if (keep_entry) t.entries.push_back(std::move(entry));
}

nlohmann::json summary(const SensorArgs& a, const Totals& t, const io::FrameSource& src, const std::string& extrinsics) {
  const io::SourceStats s = src.stats();
  nlohmann::json r{{"frames", t.frames}, {"persons", t.persons}, {"ms_per_frame", t.ms / double(std::max(t.frames, 1L))},
                   {"extrinsics", extrinsics}, {"clouds", t.clouds}, {"cloud_points", t.cloud_points},
                   {"cloud_floor_points", t.cloud_floor}, {"poses", t.entries}};
  if (src.live()) {
    r["reconnects"] = s.reconnects;
    r["gap_s"] = {{"total", s.gap_total_s}, {"max", s.gap_max_s}};
    r["dropped_frames"] = s.dropped_frames;
    if (!src.error().empty()) r["error"] = src.error();
  }
  if (src.wall_clock_stamps() && !src.live())
    r["playback"] = {{"speed", a.speed}, {"late_frames", s.late_frames}, {"max_lag_s", s.max_lag_s}};
  return r;
}

void print_text(const SensorArgs& a, const Totals& t, const nlohmann::json& result) {
  std::vector<std::vector<std::string>> rows;
  for (const auto& f : t.entries)
    rows.push_back({std::to_string(f["index"].get<int>()), f["source"], std::to_string(f["persons"].size()), fmt(f["ms"].get<double>())});
  if (rows.size() > 20) rows.resize(20);
  print_table({"frame", "source", "persons", "ms"}, rows);
  std::printf("%ld frames, %zu persons, %.1f ms per frame%s\n", t.frames, t.persons, result["ms_per_frame"].get<double>(),
              a.out_dir.empty() ? "" : (", overlays and poses.json in " + a.out_dir).c_str());
  if (t.clouds)
    std::printf("%zu semantic clouds, %zu points, %.1f %% labelled floor%s; extrinsics: %s\n", t.clouds, t.cloud_points,
                100.0 * double(t.cloud_floor) / double(std::max<std::size_t>(t.cloud_points, 1)),
                a.out_dir.empty() ? "" : " (cloud_NNNNN.ply, world frame)", result["extrinsics"].get<std::string>().c_str());
  if (result.contains("reconnects"))
    std::printf("stream: %ld reconnects, %.2f s without frames (longest gap %.2f s)\n", result["reconnects"].get<long>(),
                result["gap_s"]["total"].get<double>(), result["gap_s"]["max"].get<double>());
}

void run(SensorArgs a) {
  apply_realtime_option(a.realtime, "sensor");
  if (a.inputs.size() == 1 && a.inputs[0] == "sim") {
    if (!a.backend_url.empty()) a.sim.backend = a.backend_url;
    a.sim.json_out = a.json_out;
    return run_sim_sensor_command(a.sim);
  }
  install_stop_signals();
  const std::unique_ptr<io::FrameSource> src = io::open_frame_source(a.inputs, source_options(a));
  std::optional<io::SourceFrame> frame = src->next();
  if (!frame) throw std::runtime_error("no frames in the input" + (src->error().empty() ? "" : ": " + src->error()));
  std::string extrinsics;
  bool per_frame_pose = false;
  const Camera camera = make_camera(a, *src, *frame, &extrinsics, &per_frame_pose);
  std::fprintf(stderr, "sensor: camera '%s', extrinsics from %s\n", camera.id.c_str(), extrinsics.c_str());
  sensor::SensorNode node = make_node(a, camera);
  std::optional<BackendConnection> net;
  if (!a.backend_url.empty()) net.emplace(a, camera.id);
  if (!a.out_dir.empty()) fs::create_directories(a.out_dir);
  // Networked frames need system-clock stamps: live and paced ones have them, stills and RGB-D get them here.
  const bool restamp = net && !src->wall_clock_stamps();
  Totals t;
  for (; frame && !stop_requested(); frame = src->next()) {
    progress("sensor", t.frames + 1, a.max_frames > 0 ? a.max_frames : 0);
    if (per_frame_pose && frame->T_world_camera) node.set_T_world_camera(*frame->T_world_camera);
    process_frame(a, *frame, restamp, node, net ? &*net : nullptr, t, !src->live() || t.entries.size() < kMaxLiveFrameEntries);
  }
  nlohmann::json result = summary(a, t, *src, extrinsics);
  if (net) {
    net->take_feedback(node, 300);  // the last frame's feedback in flight
    const net::SensorLinkStats s = net->link->stats();
    result["network"] = {{"backend", a.backend_url}, {"id", camera.id}, {"poses_sent", s.poses_sent},
                         {"clouds_sent", s.clouds_sent}, {"dropped", s.dropped}, {"feedback", s.feedback},
                         {"feedback_used", node.counters().feedback_used}, {"last_round_trip_s", net->link->last_round_trip()}};
  }
  if (!a.out_dir.empty()) std::ofstream(fs::path(a.out_dir) / "poses.json") << result.dump(1) << "\n";
  a.json_out ? print_json(result) : print_text(a, t, result);
  if (!src->error().empty()) throw std::runtime_error("sensor: " + src->error());
}

const CommandRegistrar reg([](CLI::App& root) {
  auto a = std::make_shared<SensorArgs>();
  CLI::App* c = root.add_subcommand("sensor", "Run one smart edge sensor on image files, a video, an RGB-D folder or a live camera / stream");
  c->add_option("--input", a->inputs, "sim (simulated sensors over ZeroMQ), image file(s), an image folder, a video, an RGB-D folder (color/, depth/), an organised RGB-D cloud (.pcd), a camera (/dev/videoN) or a stream (rtsp://, http://, tcp://, udp://)")->required();
  c->add_option("--out", a->out_dir, "Write overlay PNGs and poses.json here");
  c->add_option("--frames", a->max_frames, "At most this many frames (default: all; a video: 100; a live input: until SIGINT/SIGTERM)");
  c->add_option("--cloud-period", a->cloud_period, "Seconds between semantic clouds (default 1; 0: every frame with depth)")
      ->check(CLI::NonNegativeNumber);
  c->add_option("--skip", a->skip, "Video: start at this frame (the ones before are read and dropped)")->check(CLI::NonNegativeNumber);
  c->add_option("--models", a->models, "Directory of the converted networks (default: third_party/models)");
  c->add_option("--engine", a->engine, "Inference backend: auto, onnxruntime or opencv")
      ->check(CLI::IsMember({"auto", "onnxruntime", "opencv"}));
  c->add_option("--pose-model", a->pose_model, "Top-down pose network: lightning (default: fastest) or thunder (more accurate, slower; docs/cameras.md)")
      ->check(CLI::IsMember(sensor::pose_model_names()));
  c->add_option("--backend", a->backend_url, "Backend address tcp://HOST:PORT: publish every output, apply the feedback (any input)");
  c->add_option("--id", a->sim.ids, "--input sim: camera id(s) to run (default: all of the rig); real input: this sensor's rig id (default sensor)");
  c->add_option("--rig", a->sim.rig, "--input sim: sim or sim:C (the simulated hall with 20 or C cameras); real input: a rig file whose camera --id gives this sensor's intrinsics and extrinsics");
  c->add_option("--persons", a->sim.persons, "--input sim: people in the simulated scene");
  c->add_option("--seed", a->sim.seed, "--input sim: scene seed (the backend's and all sensors' must agree)");
  c->add_option("--duration", a->sim.duration, "--input sim: seconds to run (0: until SIGINT/SIGTERM)");
  c->add_option("--curve-key", a->sim.curve_key, "With --backend: this sensor's CURVE key file");
  c->add_option("--ready-file", a->sim.ready_file, "--input sim: create this file once the first pose lists are published");
  c->add_option("--server-key", a->sim.server_key, "With --backend: the backend's public key file");
  c->add_option("--start-at", a->start_at, "Video played in real time: system-clock epoch ns of its first frame, the same for every sensor (default: now; with --backend a video is always played in real time)");
  c->add_option("--speed", a->speed, "Video played in real time at this speed factor (default 1; frame i is stamped start + t_i / speed)")
      ->check(CLI::PositiveNumber);
  c->add_option("--max-reconnect-s", a->max_reconnect_s, "Live input: give up (exit 1) when a dropped stream stays away this long (default 0: keep trying, reported on stderr)")
      ->check(CLI::NonNegativeNumber);
  c->add_option("--threads", a->threads, "Inference threads (default 2; 1 when several sensors share a machine)")->check(CLI::PositiveNumber);
  c->add_option("--realtime", a->realtime, kRealtimeHelp);
  c->add_flag("--json", a->json_out, "Print one JSON object with the results on stdout");
  c->callback([a] { run(*a); });
});

}  // namespace
}  // namespace edgescene::apps
