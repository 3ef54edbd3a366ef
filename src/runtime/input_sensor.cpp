#include "runtime/input_sensor.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>

#include "core/rig_io.hpp"
#include "core/semantic_classes.hpp"
#include "core/skeleton.hpp"
#include "eval/datasets/pointcloud_io.hpp"
#include "io/pose2d_overlay.hpp"
#include "runtime/networked_sensor_loop.hpp"
#include "sensor/centernet_detector.hpp"
#include "sensor/cloud/ground_plane.hpp"
#include "sensor/movenet_pose.hpp"
#include "sensor/sensor_node.hpp"
#include "sensor/sensor_node_options.hpp"

namespace edgescene::runtime {
namespace {

namespace fs = std::filesystem;

nlohmann::json to_json(const PoseView& view) {
  nlohmann::json persons = nlohmann::json::array();
  for (const Person2D& p : view.persons) {
    nlohmann::json kps = nlohmann::json::array();
    for (int j = 0; j < kNumCocoJoints; ++j) {
      const auto& k = p.keypoints[j];
      kps.push_back({{"name", joint_name(j)},
                     {"x", k.px.x()},
                     {"y", k.px.y()},
                     {"conf", k.conf},
                     {"cov", {k.cov(0, 0), k.cov(0, 1), k.cov(1, 1)}},
                     {"depth", k.depth},
                     {"depth_sigma", k.depth_sigma},
                     {"occluded", k.occluded}});
    }
    persons.push_back({{"score", p.score},
                       {"box", {p.box[0], p.box[1], p.box[2], p.box[3]}},
                       {"track_id", p.track_id},
                       {"keypoints", kps}});
  }
  return persons;
}

struct CloudSummary {
  std::size_t points = 0, floor = 0;
};

/// Counts the cloud's floor-labelled points and, when `path` is set, writes it as PLY in the world
/// frame (colour = argmax class, label, its probability).
CloudSummary summarise_and_write(const SemanticCloud& cloud, const Eigen::Isometry3d& T_world_camera,
                                 const fs::path& path) {
  CloudSummary summary;
  eval::PointCloudData ply;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const auto probs = cloud.class_probs(i);
    const int cls = int(std::max_element(probs.begin(), probs.end()) - probs.begin());
    ++summary.points, summary.floor += cls == semantic::kFloor;
    if (path.empty()) continue;
    ply.points.push_back((T_world_camera * cloud.points[i].cast<double>()).cast<float>());
    const semantic::Rgb rgb = semantic::class_color(cls);
    ply.colors.push_back({rgb.r, rgb.g, rgb.b});
    ply.labels.push_back(cls);
    ply.probs.push_back(probs[cls]);
  }
  if (!path.empty()) eval::write_ply(path, ply);
  return summary;
}

std::string two_decimals(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.2f", v);
  return text;
}

/// The rig's camera `id` as this sensor's calibration, checked against the input's size.
Camera rig_camera(const InputSensorOptions& options, const Camera& input_camera) {
  const Rig rig = load_rig(options.rig_file);
  const Camera* c = rig.find(options.id);
  if (!c)
    throw std::runtime_error("sensor: camera '" + options.id + "' is not in the rig " + options.rig_file +
                             " (give --id)");
  const Eigen::Vector2i size = input_camera.image_size;
  if (c->image_size != size)
    throw std::runtime_error("sensor: the rig's camera '" + options.id + "' is " + std::to_string(c->image_size.x()) +
                             "x" + std::to_string(c->image_size.y()) + ", the input " + std::to_string(size.x()) + "x" +
                             std::to_string(size.y()));
  return Camera(options.id, input_camera.kind, c->image_size, c->K(), c->distortion, c->T_world_camera());
}

struct SensorCamera {
  Camera camera;
  std::string extrinsics;       ///< where the extrinsics came from (summary)
  bool per_frame_pose = false;  ///< the source's per-frame poses move the camera
};

/// This sensor's camera: the input's size and intrinsics, the rig's calibration when given, else the
/// source's per-frame poses, else the floor of the first depth frame.
SensorCamera make_camera(const InputSensorOptions& options, const io::FrameSource& source,
                         const io::SourceFrame& first) {
  const int w = first.rgb.width, h = first.rgb.height;
  Eigen::Matrix3d K = source.calibration().K;
  if (K(0, 0) == 0) K << w, 0, 0.5 * w, 0, w, 0.5 * h, 0, 0, 1;  // uncalibrated stills: ~53° field of view
  SensorCamera result{Camera(options.id, first.depth.empty() ? CameraKind::kRgb : CameraKind::kRgbd, {w, h}, K, {},
                             Eigen::Isometry3d::Identity()),
                      source.calibration().extrinsics, false};
  bool have_pose = first.T_world_camera.has_value();
  const bool from_rig = !options.rig_file.empty();
  result.per_frame_pose = have_pose && !from_rig;  // the rig's mounting wins
  if (from_rig) {                                  // a deployment's rig file: this sensor's calibration
    result.camera = rig_camera(options, result.camera);
    result.extrinsics = "rig " + options.rig_file;
    have_pose = true;
  } else if (!have_pose && !first.depth.empty()) {
    // No calibration: the floor of the first depth frame (RANSAC) gives up and height; yaw is arbitrary.
    if (const auto ground = sensor::cloud::floor_from_depth(first.depth, K)) {
      result.camera.set_T_world_camera(sensor::cloud::T_world_camera_from_ground(*ground));
      result.extrinsics = "RANSAC floor of " + first.label + " (camera " + two_decimals(ground->d) + " m above it)";
      have_pose = true;
    } else {
      result.extrinsics = "none (no floor found in " + first.label + ")";
    }
  }
  if (!have_pose && !first.depth.empty())
    std::fprintf(stderr,
                 "sensor: no extrinsics and no floor in view: the clouds' floor / wall labels are not meaningful\n");
  if (result.per_frame_pose) result.camera.set_T_world_camera(*first.T_world_camera);
  return result;
}

sensor::SensorNode make_node(const InputSensorOptions& options, const Camera& camera) {
  sensor::SensorModels models;
  sensor::CenterNetOptions detector;
  detector.model = sensor::model_file(options.models_dir, "centernet", options.engine.backend);
  detector.engine = options.engine;
  models.detector = std::make_unique<sensor::CenterNetDetector>(detector);
  models.pose = std::make_unique<sensor::MoveNetPose>(
      sensor::movenet_options(options.models_dir, options.pose_model, options.engine));
  sensor::SensorNodeOptions node_options;
  if (options.cloud_period >= 0) node_options.cloud_period = options.cloud_period;
  // The detector's ~1 Hz is of the recording's time: a video played at speed F is stamped t / F, so
  // the period in stamps is 1 / F s (the same frames as `mocap`, which stamps t itself).
  if (options.source.playback.paced) node_options.detector_period /= options.source.playback.speed;
  return sensor::SensorNode(camera, node_options, std::move(models));
}

struct Totals {
  long frames = 0;
  double ms = 0;
  std::size_t persons = 0, clouds = 0, cloud_points = 0, cloud_floor = 0;
  nlohmann::json entries = nlohmann::json::array();
};

/// The frames of one run: each through the node (and, networked, the network step), its entry in the
/// summary and its files in out_dir.
class InputSensorRun {
 public:
  InputSensorRun(const InputSensorOptions& options, sensor::SensorNode node, bool restamp)
      : options_(options), node_(std::move(node)), restamp_(restamp) {
    if (options.networked) {
      NetworkedSensorOptions network_options;
      network_options.link = options.link;
      network_.emplace(context_, std::move(*node_), network_options);
      node_.reset();
    }
  }

  sensor::SensorNode& node() { return network_ ? network_->node() : *node_; }
  const Totals& totals() const { return totals_; }

  void process(io::SourceFrame& in, bool keep_entry) {
    const long index = totals_.frames++;
    sensor::SensorFrame frame;
    frame.camera_id = node().camera().id;
    frame.stamp = restamp_ ? system_clock_ns() : in.stamp;
    if (network_) network_->take_feedback(0);
    frame.rgb = std::move(in.rgb);
    if (in.depth.width == frame.rgb.width && in.depth.height == frame.rgb.height) frame.depth = std::move(in.depth);
    sensor::SensorOutput output = network_ ? network_->process_and_publish(frame) : node().process(frame);
    if (network_ && output.cloud) network_->publish_cloud(*output.cloud);
    nlohmann::json entry = record(index, in.label, frame, output);
    if (!options_.out_dir.empty()) {
      char name[32];
      std::snprintf(name, sizeof name, "overlay_%05ld.png", index);
      io::write_pose_overlay(frame.rgb, output.poses, fs::path(options_.out_dir) / name);
    }
    if (keep_entry) totals_.entries.push_back(std::move(entry));
  }

  /// The last frame's feedback in flight, then what the network step counted; null without a backend.
  nlohmann::json finish_network() {
    if (!network_) return nullptr;
    network_->take_feedback(options_.final_feedback_ms);
    const NetworkedSensorReport r = network_->report();
    return {{"backend", options_.link.backend},
            {"id", r.id},
            {"poses_sent", r.stats.poses_sent},
            {"clouds_sent", r.stats.clouds_sent},
            {"dropped", r.stats.dropped},
            {"feedback", r.stats.feedback},
            {"feedback_used", r.feedback_used},
            {"unanswered", r.unanswered},
            {"last_round_trip_s", r.last_round_trip_s}};
  }

 private:
  const InputSensorOptions& options_;
  std::optional<sensor::SensorNode> node_;
  net::Context context_;
  std::optional<NetworkedSensor> network_;
  bool restamp_;
  Totals totals_;

  /// The frame's summary entry; its cloud (if any) counted and written.
  nlohmann::json record(long index, const std::string& label, const sensor::SensorFrame& frame,
                        const sensor::SensorOutput& output) {
    const auto& timings = output.timings;
    const double ms = timings.detect_ms + timings.pose_ms + timings.fusion_ms + timings.depth_ms;
    totals_.ms += ms;
    totals_.persons += output.poses.persons.size();
    nlohmann::json entry{{"index", index},
                         {"source", label},
                         {"stamp", frame.stamp},
                         {"ms", ms},
                         {"detect_ms", timings.detect_ms},
                         {"pose_ms", timings.pose_ms},
                         {"persons", to_json(output.poses)}};
    if (!output.cloud) return entry;
    char name[32];
    std::snprintf(name, sizeof name, "cloud_%05ld.ply", index);
    const CloudSummary cloud =
        summarise_and_write(*output.cloud, node().camera().T_world_camera(),
                            options_.out_dir.empty() ? fs::path() : fs::path(options_.out_dir) / name);
    ++totals_.clouds, totals_.cloud_points += cloud.points, totals_.cloud_floor += cloud.floor;
    entry["cloud"] = {{"points", cloud.points},
                      {"floor_points", cloud.floor},
                      {"segment_ms", timings.segment_ms},
                      {"cloud_ms", timings.cloud_ms},
                      {"file", options_.out_dir.empty() ? "" : name}};
    return entry;
  }
};

nlohmann::json summary(const InputSensorOptions& options, const Totals& t, const io::FrameSource& source,
                       const std::string& extrinsics) {
  const io::SourceStats stats = source.stats();
  nlohmann::json r{{"frames", t.frames},
                   {"persons", t.persons},
                   {"ms_per_frame", t.ms / double(std::max(t.frames, 1L))},
                   {"extrinsics", extrinsics},
                   {"clouds", t.clouds},
                   {"cloud_points", t.cloud_points},
                   {"cloud_floor_points", t.cloud_floor},
                   {"poses", t.entries}};
  if (source.live()) {
    r["reconnects"] = stats.reconnects;
    r["gap_s"] = {{"total", stats.gap_total_s}, {"max", stats.gap_max_s}};
    r["dropped_frames"] = stats.dropped_frames;
    if (!source.error().empty()) r["error"] = source.error();
  }
  if (source.wall_clock_stamps() && !source.live())
    r["playback"] = {
        {"speed", options.source.playback.speed}, {"late_frames", stats.late_frames}, {"max_lag_s", stats.max_lag_s}};
  return r;
}

}  // namespace

InputSensorResult run_input_sensor(const InputSensorOptions& options) {
  const std::unique_ptr<io::FrameSource> source = io::open_frame_source(options.inputs, options.source);
  std::optional<io::SourceFrame> frame = source->next();
  if (!frame)
    throw std::runtime_error("no frames in the input" + (source->error().empty() ? "" : ": " + source->error()));
  const SensorCamera camera = make_camera(options, *source, *frame);
  std::fprintf(stderr, "sensor: camera '%s', extrinsics from %s\n", camera.camera.id.c_str(),
               camera.extrinsics.c_str());
  // Networked frames need system-clock stamps: live and paced ones have them, stills and RGB-D get them here.
  InputSensorRun run(options, make_node(options, camera.camera), options.networked && !source->wall_clock_stamps());
  if (!options.out_dir.empty()) fs::create_directories(options.out_dir);
  for (; frame && !(options.stop && *options.stop); frame = source->next()) {
    if (options.progress) options.progress(run.totals().frames + 1);
    if (camera.per_frame_pose && frame->T_world_camera) run.node().set_T_world_camera(*frame->T_world_camera);
    run.process(*frame, !source->live() || run.totals().entries.size() < options.max_live_entries);
  }
  InputSensorResult result{summary(options, run.totals(), *source, camera.extrinsics), source->error()};
  if (const nlohmann::json network = run.finish_network(); !network.is_null()) result.summary["network"] = network;
  if (!options.out_dir.empty())
    std::ofstream(fs::path(options.out_dir) / "poses.json") << result.summary.dump(1) << "\n";
  return result;
}

}  // namespace edgescene::runtime
