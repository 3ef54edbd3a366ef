// `edgescene sensor --input …`: one smart edge sensor (SensorNode: CenterNet at ~1 Hz + keypoint-
// tracked crops, batched MoveNet, decoding, 2.5D keypoints when there is depth) on image files, a
// video, an RGB-D folder (the slambook layout of shared/data/rgbd: color/, depth/, pose.txt; or the TUM
// RGB-D benchmark layout: rgb.txt, depth.txt, groundtruth.txt) or an organised RGB-D cloud (.pcd:
// colour + z per pixel, intrinsics fitted to its points).
// Writes the 2.5D poses as JSON, overlay PNGs (boxes, skeletons coloured by joint, occluded joints
// orange) and, with depth, the semantic clouds as PLY in the world frame. Extrinsics, in this order: the
// camera of --rig FILE --id ID; a posed RGB-D folder's poses after the one-time floor calibration
// (eval/rgbd_floor_calibration); else the floor of the first depth frame by RANSAC (z up, floor z = 0).
// With --backend tcp://HOST:PORT every output also goes to a backend over the net layer (net/sensor_link:
// Pose25DList every frame, semantic clouds when due) and the feedback received is applied to the
// following frames (frames are then stamped with the system clock at capture).
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "apps/command.hpp"
#include "runtime/realtime.hpp"
#include "apps/models_dir.hpp"
#include "apps/output.hpp"
#include "apps/sim_sensor_command.hpp"
#include "core/rig_io.hpp"
#include "core/semantic_classes.hpp"
#include "core/skeleton.hpp"
#include "eval/datasets/organised_cloud.hpp"
#include "eval/datasets/pointcloud_io.hpp"
#include "eval/datasets/rgbd_floor_calibration.hpp"
#include "eval/datasets/rgbd_sequence.hpp"
#include "eval/datasets/tum_rgbd.hpp"
#include "net/sensor_link.hpp"
#include "sensor/centernet_detector.hpp"
#include "sensor/cloud/ground_plane.hpp"
#include "sensor/movenet_pose.hpp"
#include "sensor/sensor_node.hpp"
#include "sensor/sensor_node_options.hpp"

namespace edgescene::apps {
using namespace edgescene::runtime;
namespace {

namespace fs = std::filesystem;

struct SensorArgs {
  std::vector<std::string> inputs;
  std::string out_dir, models, backend_url, engine = "auto";
  int max_frames = 0;  // 0 = all (video: 100)
  double cloud_period = -1;  // s; < 0: the node's default (1 Hz)
  int skip = 0;        // video frames dropped before the first one processed
  int realtime = 0;    // SCHED_FIFO priority, 0 = off
  bool json_out = false;
  SimSensorArgs sim;   // --input sim: simulated sensors of the shared scene over ZeroMQ
};

/// One input frame: colour (BGR, as OpenCV reads it), optional depth (m), its stamp and a label, and
/// the camera pose when the input has one per frame (a posed RGB-D sequence). RGB-D folders' frames are
/// read when processed and released after (a TUM sequence has thousands: ≈ 2 MB each in memory).
struct InputFrame {
  cv::Mat bgr;
  DepthImage depth;
  Stamp stamp = 0;
  std::string label;
  std::optional<Eigen::Isometry3d> T_world_camera;
  fs::path rgb_file{}, depth_file{};  ///< set: read lazily by load()
  double depth_scale = 0;
};

bool is_image(const fs::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), ::tolower);
  return e == ".png" || e == ".jpg" || e == ".jpeg" || e == ".bmp" || e == ".ppm" || e == ".pgm";
}

std::vector<fs::path> sorted_images(const fs::path& dir) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && is_image(e.path())) files.push_back(e.path());
  std::sort(files.begin(), files.end(), [](const fs::path& a, const fs::path& b) {
    const auto na = a.stem().string(), nb = b.stem().string();
    return na.size() != nb.size() ? na.size() < nb.size() : na < nb;  // numeric stems in order
  });
  return files;
}

DepthImage load_depth(const fs::path& file, double depth_scale) {
  const auto raw = eval::read_depth_image(file);
  DepthImage d(raw.width, raw.height, 1);
  for (std::size_t k = 0; k < raw.raw.size(); ++k) d.data[k] = float(raw.raw[k] * depth_scale);
  return d;
}

void load(InputFrame& f) {
  if (!f.rgb_file.empty() && f.bgr.empty()) {
    f.bgr = cv::imread(f.rgb_file.string());
    if (!f.depth_file.empty()) f.depth = load_depth(f.depth_file, f.depth_scale);
  }
  if (f.bgr.empty()) throw std::runtime_error("cannot read image: " + f.label);
}

void unload(InputFrame& f) {
  if (f.rgb_file.empty()) return;
  f.bgr.release();
  f.depth = DepthImage();
}

/// A posed sequence's K and floor alignment. With poses the signed fy stays (ICL-NUIM's fy < 0 is part
/// of its pose convention); without, |fy| keeps the camera frame right-handed with y down, as the
/// RANSAC floor expects.
Eigen::Isometry3d sequence_calibration(const eval::RgbdSequence& seq, Eigen::Matrix3d* K, std::string* extrinsics) {
  const bool posed = !seq.T_world_camera.empty();
  const auto& I = seq.intrinsics;
  *K << I.fx, 0, I.cx, 0, posed ? I.fy : std::abs(I.fy), I.cy, 0, 0, 1;
  if (!posed) return Eigen::Isometry3d::Identity();
  const eval::FloorCalibration cal = eval::calibrate_floor(seq);
  *extrinsics = cal.refined ? "sequence poses, floor calibrated (" + std::to_string(cal.inliers) + " floor points)"
                            : "sequence poses, floor from the height percentile (plane fit failed)";
  return cal.align;
}

/// Reads every frame the inputs name (up to max_frames); RGB-D folders also give depth, intrinsics and,
/// with poses, per-frame poses in a floor-calibrated world (z up, floor z = 0; *extrinsics says so).
std::vector<InputFrame> read_inputs(const SensorArgs& a, Eigen::Matrix3d* K, std::string* extrinsics) {
  std::vector<InputFrame> frames;
  const int limit = a.max_frames > 0 ? a.max_frames : 1 << 30;
  constexpr Stamp kSecond = 1'000'000'000;
  for (const std::string& in : a.inputs) {
    const fs::path p(in);
    if (eval::is_tum_rgbd(p)) {  // TUM RGB-D benchmark layout: rgb.txt, depth.txt, groundtruth.txt
      const eval::TumSequence tum = eval::open_tum_rgbd(p);
      if (tum.frames.empty()) throw std::runtime_error(in + ": no colour image has a depth image within 20 ms");
      if (tum.unmatched_rgb) std::fprintf(stderr, "%s: %zu colour images without depth skipped\n", in.c_str(), tum.unmatched_rgb);
      const eval::RgbdSequence seq = eval::as_rgbd_sequence(tum);
      const Eigen::Isometry3d align = sequence_calibration(seq, K, extrinsics);
      for (std::size_t i = 0; i < tum.frames.size() && int(frames.size()) < limit; ++i) {
        const eval::TumFrame& t = tum.frames[i];
        InputFrame f{{}, {}, Stamp(std::llround(t.stamp * 1e9)), t.rgb.string(), std::nullopt, t.rgb, t.depth, tum.intrinsics.depth_scale};
        if (!seq.T_world_camera.empty()) f.T_world_camera = align * seq.T_world_camera[i];
        frames.push_back(std::move(f));
      }
    } else if (fs::is_directory(p / "color")) {  // RGB-D folder, slambook layout: color/, depth/, pose.txt
      const auto seq = eval::open_rgbd_sequence(p, eval::RgbdPoses::kOptional);
      const Eigen::Isometry3d align = sequence_calibration(seq, K, extrinsics);
      const auto colours = sorted_images(p / "color");
      for (std::size_t i = 0; i < colours.size() && int(frames.size()) < limit; ++i) {
        InputFrame f{{}, {}, Stamp(i) * kSecond / 30, colours[i].string(), std::nullopt, colours[i], {}, seq.intrinsics.depth_scale};
        if (i < seq.T_world_camera.size()) f.T_world_camera = align * seq.T_world_camera[i];
        if (i < seq.depth_files.size()) f.depth_file = seq.depth_files[i];
        frames.push_back(std::move(f));
      }
    } else if (p.extension() == ".pcd" || p.extension() == ".PCD") {  // organised RGB-D cloud: colour + z, K fitted
      const eval::OrganisedRgbd c = eval::rgbd_from_organised_cloud(eval::read_pcd(p));
      *K = c.K;
      std::fprintf(stderr, "%s: K fitted to %zu points (fx %.2f fy %.2f cx %.2f cy %.2f, rms %.3f px)\n", in.c_str(), c.fit_points,
                   c.K(0, 0), c.K(1, 1), c.K(0, 2), c.K(1, 2), c.fit_rms_px);
      cv::Mat bgr;
      cv::cvtColor(cv::Mat(c.rgb.height, c.rgb.width, CV_8UC3, const_cast<std::uint8_t*>(c.rgb.data.data())), bgr, cv::COLOR_RGB2BGR);
      if (int(frames.size()) < limit) frames.push_back({bgr, c.depth, Stamp(frames.size()) * 10 * kSecond, p.string(), std::nullopt});
    } else if (fs::is_directory(p)) {
      for (const auto& file : sorted_images(p))
        if (int(frames.size()) < limit)
          frames.push_back({cv::imread(file.string()), {}, Stamp(frames.size()) * 10 * kSecond, file.string(), std::nullopt});
    } else if (is_image(p)) {  // unrelated stills: 10 s apart, so the detector runs on each
      frames.push_back({cv::imread(p.string()), {}, Stamp(frames.size()) * 10 * kSecond, p.string(), std::nullopt});
    } else {
      cv::VideoCapture cap(p.string());
      if (!cap.isOpened()) throw std::runtime_error("cannot open input (not an image, video or RGB-D folder): " + in);
      const double fps = cap.get(cv::CAP_PROP_FPS) > 0 ? cap.get(cv::CAP_PROP_FPS) : 30;
      const int video_limit = a.max_frames > 0 ? limit : int(frames.size()) + 100;
      cv::Mat m;
      for (int i = 0; int(frames.size()) < video_limit && cap.read(m); ++i)
        if (i >= a.skip) frames.push_back({m.clone(), {}, Stamp(i / fps * kSecond), p.string() + "#" + std::to_string(i), std::nullopt});
    }
  }
  for (const auto& f : frames)
    if (f.bgr.empty() && f.rgb_file.empty()) throw std::runtime_error("cannot read image: " + f.label);
  return frames;
}

ImageU8 to_rgb(const cv::Mat& bgr) {
  ImageU8 img(bgr.cols, bgr.rows, 3);
  cv::Mat view(bgr.rows, bgr.cols, CV_8UC3, img.data.data());
  cv::cvtColor(bgr, view, cv::COLOR_BGR2RGB);
  return img;
}

/// COCO-17 limbs for the overlay.
constexpr std::pair<int, int> kLimbs[] = {{kNose, kLEye}, {kNose, kREye}, {kLEye, kLEar}, {kREye, kREar},
                                          {kLShoulder, kRShoulder}, {kLShoulder, kLElbow}, {kLElbow, kLWrist},
                                          {kRShoulder, kRElbow}, {kRElbow, kRWrist}, {kLShoulder, kLHip},
                                          {kRShoulder, kRHip}, {kLHip, kRHip}, {kLHip, kLKnee}, {kLKnee, kLAnkle},
                                          {kRHip, kRKnee}, {kRKnee, kRAnkle}};

cv::Scalar joint_colour(int j) {  // hue around the colour wheel by joint index (BGR)
  cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar(j * 170 / kNumCocoJoints, 255, 255)), bgr;
  cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
  const auto c = bgr.at<cv::Vec3b>(0, 0);
  return {double(c[0]), double(c[1]), double(c[2])};
}

void draw_overlay(cv::Mat& img, const PoseView& view) {
  const cv::Scalar orange(0, 140, 255);
  for (const Person2D& p : view.persons) {
    cv::rectangle(img, cv::Point2d(p.box[0], p.box[1]), cv::Point2d(p.box[2], p.box[3]), cv::Scalar(255, 255, 255), 1);
    for (auto [a, b] : kLimbs) {
      const auto &ka = p.keypoints[a], &kb = p.keypoints[b];
      if ((ka.valid() || ka.occluded) && (kb.valid() || kb.occluded))
        cv::line(img, cv::Point2d(ka.px.x(), ka.px.y()), cv::Point2d(kb.px.x(), kb.px.y()), joint_colour(b), 2, cv::LINE_AA);
    }
    for (int j = 0; j < kNumCocoJoints; ++j) {
      const auto& k = p.keypoints[j];
      if (!k.valid() && !k.occluded) continue;
      cv::circle(img, cv::Point2d(k.px.x(), k.px.y()), 4, k.occluded ? orange : joint_colour(j), cv::FILLED, cv::LINE_AA);
    }
  }
}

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

void run(SensorArgs a) {
  apply_realtime_option(a.realtime, "sensor");
  if (a.inputs.size() == 1 && a.inputs[0] == "sim") {
    if (!a.backend_url.empty()) a.sim.backend = a.backend_url;
    a.sim.json_out = a.json_out;
    return run_sim_sensor_command(a.sim);
  }
  Eigen::Matrix3d K = Eigen::Matrix3d::Zero();
  std::string extrinsics = "none";
  std::vector<InputFrame> frames = read_inputs(a, &K, &extrinsics);
  if (frames.empty()) throw std::runtime_error("no frames in the input");
  load(frames.front());  // its size and depth define the camera
  const int w = frames[0].bgr.cols, h = frames[0].bgr.rows;
  if (K(0, 0) == 0) K << w, 0, 0.5 * w, 0, w, 0.5 * h, 0, 0, 1;  // uncalibrated stills: ~53° field of view
  const bool networked = !a.backend_url.empty();
  if (a.sim.ids.size() > 1) throw std::runtime_error("sensor: one --id for a real input");
  const std::string id = a.sim.ids.empty() ? "sensor" : a.sim.ids[0];
  Camera camera(id, frames[0].depth.empty() ? CameraKind::kRgb : CameraKind::kRgbd, {w, h}, K, {}, Eigen::Isometry3d::Identity());
  bool have_pose = frames[0].T_world_camera.has_value();
  const bool from_rig = a.sim.rig != "sim" && a.sim.rig.rfind("sim:", 0) != 0;
  if (from_rig) {  // a deployment's rig file: this sensor's calibration
    const Rig rig = load_rig(a.sim.rig);
    const Camera* c = rig.find(id);
    if (!c) throw std::runtime_error("sensor: camera '" + id + "' is not in the rig " + a.sim.rig + " (give --id)");
    if (c->image_size != Eigen::Vector2i(w, h))
      throw std::runtime_error("sensor: the rig's camera '" + id + "' is " + std::to_string(c->image_size.x()) + "x" +
                               std::to_string(c->image_size.y()) + ", the input " + std::to_string(w) + "x" + std::to_string(h));
    camera = Camera(id, camera.kind, c->image_size, c->K(), c->distortion, c->T_world_camera());
    extrinsics = "rig " + a.sim.rig;
    have_pose = true;
  } else if (!have_pose) {
    // No calibration: the floor of the first depth frame (RANSAC) gives up and height; yaw is arbitrary.
    for (InputFrame& f : frames) {
      load(f);
      if (f.depth.empty()) continue;
      if (const auto ground = sensor::cloud::floor_from_depth(f.depth, K)) {
        camera.set_T_world_camera(sensor::cloud::T_world_camera_from_ground(*ground));
        extrinsics = "RANSAC floor of " + f.label + " (camera " + fmt(ground->d) + " m above it)";
        have_pose = true;
      } else {
        extrinsics = "none (no floor found in " + f.label + ")";
      }
      break;
    }
  }
  if (!have_pose && !frames[0].depth.empty())
    std::fprintf(stderr, "sensor: no extrinsics and no floor in view: the clouds' floor / wall labels are not meaningful\n");
  const bool per_frame_pose = frames[0].T_world_camera.has_value() && !from_rig;  // the rig's mounting wins
  if (per_frame_pose) camera.set_T_world_camera(*frames[0].T_world_camera);
  std::fprintf(stderr, "sensor: camera '%s', extrinsics from %s\n", id.c_str(), extrinsics.c_str());

  const std::string dir = models_dir(a.models);
  sensor::EngineOptions engine;
  engine.backend = a.engine == "opencv" ? sensor::EngineBackend::kOpenCv
                   : a.engine == "onnxruntime" ? sensor::EngineBackend::kOnnxRuntime : sensor::EngineBackend::kAuto;
  sensor::SensorModels models;
  sensor::CenterNetOptions det;
  det.model = sensor::model_file(dir, "centernet", engine.backend);
  det.engine = engine;
  models.detector = std::make_unique<sensor::CenterNetDetector>(det);
  sensor::MoveNetOptions pose;
  pose.model = sensor::model_file(dir, "movenet-lightning", engine.backend);
  pose.engine = engine;
  models.pose = std::make_unique<sensor::MoveNetPose>(pose);
  sensor::SensorNodeOptions options;
  if (a.cloud_period >= 0) options.cloud_period = a.cloud_period;
  sensor::SensorNode node(camera, options, std::move(models));

  std::unique_ptr<net::Context> ctx;
  std::unique_ptr<net::SensorLink> link;
  if (networked) {
    net::SensorLinkOptions lo;
    lo.backend = a.backend_url;
    if (!a.sim.curve_key.empty()) {
      if (a.sim.server_key.empty()) throw std::runtime_error("sensor: --curve-key needs --server-key");
      lo.sockets.curve = net::CurveOptions{net::CurveOptions::Role::kClient, net::load_curve_keys(a.sim.curve_key),
                                           net::load_curve_keys(a.sim.server_key).public_key};
    }
    ctx = std::make_unique<net::Context>();
    link = std::make_unique<net::SensorLink>(*ctx, camera.id, lo);
  }
  const auto system_ns = [] {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
  };
  const auto take_feedback = [&](int timeout_ms) {
    while (auto fb = link->poll_feedback(timeout_ms)) node.apply(*fb, system_ns()), timeout_ms = 0;
  };
  if (!a.out_dir.empty()) fs::create_directories(a.out_dir);
  nlohmann::json out_frames = nlohmann::json::array();
  double total_ms = 0;
  std::size_t total_persons = 0, clouds = 0, cloud_points = 0, cloud_floor = 0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    progress("sensor", long(i + 1), long(frames.size()));
    load(frames[i]);
    if (per_frame_pose && frames[i].T_world_camera) node.set_T_world_camera(*frames[i].T_world_camera);
    sensor::SensorFrame f;
    f.camera_id = camera.id;
    f.stamp = networked ? system_ns() : frames[i].stamp;
    if (networked) take_feedback(0);
    f.rgb = to_rgb(frames[i].bgr);
    if (frames[i].depth.width == w && frames[i].depth.height == h) f.depth = frames[i].depth;
    sensor::SensorOutput o = node.process(f);
    if (networked) {
      if (o.poses.feedback_delay < 0) o.poses.feedback_delay = link->last_round_trip();
      link->send(o.poses);
      if (o.cloud) link->send(*o.cloud);
    }
    const double ms = o.timings.detect_ms + o.timings.pose_ms + o.timings.fusion_ms + o.timings.depth_ms;
    total_ms += ms;
    total_persons += o.poses.persons.size();
    out_frames.push_back({{"index", i}, {"source", frames[i].label}, {"stamp", f.stamp}, {"ms", ms},
                          {"detect_ms", o.timings.detect_ms}, {"pose_ms", o.timings.pose_ms},
                          {"persons", to_json(o.poses)}});
    if (o.cloud) {
      char name[32];
      std::snprintf(name, sizeof name, "cloud_%05zu.ply", i);
      const CloudSummary cs = summarise_and_write(*o.cloud, node.camera().T_world_camera(),
                                                  a.out_dir.empty() ? fs::path() : fs::path(a.out_dir) / name);
      ++clouds, cloud_points += cs.points, cloud_floor += cs.floor;
      out_frames.back()["cloud"] = {{"points", cs.points}, {"floor_points", cs.floor}, {"segment_ms", o.timings.segment_ms},
                                    {"cloud_ms", o.timings.cloud_ms}, {"file", a.out_dir.empty() ? "" : name}};
    }
    if (!a.out_dir.empty()) {
      cv::Mat overlay = frames[i].bgr.clone();
      draw_overlay(overlay, o.poses);
      char name[32];
      std::snprintf(name, sizeof name, "overlay_%05zu.png", i);
      cv::imwrite((fs::path(a.out_dir) / name).string(), overlay);
    }
    unload(frames[i]);
  }
  nlohmann::json result{{"frames", frames.size()}, {"persons", total_persons},
                        {"ms_per_frame", total_ms / double(frames.size())}, {"extrinsics", extrinsics},
                        {"clouds", clouds}, {"cloud_points", cloud_points}, {"cloud_floor_points", cloud_floor},
                        {"poses", out_frames}};
  if (networked) {
    take_feedback(300);  // the last frame's feedback in flight
    const net::SensorLinkStats s = link->stats();
    result["network"] = {{"backend", a.backend_url}, {"id", camera.id}, {"poses_sent", s.poses_sent},
                         {"clouds_sent", s.clouds_sent}, {"dropped", s.dropped}, {"feedback", s.feedback},
                         {"feedback_used", node.counters().feedback_used}, {"last_round_trip_s", link->last_round_trip()}};
  }
  if (!a.out_dir.empty()) std::ofstream(fs::path(a.out_dir) / "poses.json") << result.dump(1) << "\n";
  if (a.json_out) {
    print_json(result);
    return;
  }
  std::vector<std::vector<std::string>> rows;
  for (const auto& f : out_frames)
    rows.push_back({std::to_string(f["index"].get<int>()), f["source"], std::to_string(f["persons"].size()), fmt(f["ms"].get<double>())});
  if (rows.size() > 20) rows.resize(20);
  print_table({"frame", "source", "persons", "ms"}, rows);
  std::printf("%zu frames, %zu persons, %.1f ms per frame%s\n", frames.size(), total_persons, total_ms / double(frames.size()),
              a.out_dir.empty() ? "" : (", overlays and poses.json in " + a.out_dir).c_str());
  if (clouds)
    std::printf("%zu semantic clouds, %zu points, %.1f %% labelled floor%s; extrinsics: %s\n", clouds, cloud_points,
                100.0 * double(cloud_floor) / double(std::max<std::size_t>(cloud_points, 1)),
                a.out_dir.empty() ? "" : " (cloud_NNNNN.ply, world frame)", extrinsics.c_str());
}

const CommandRegistrar reg([](CLI::App& root) {
  auto a = std::make_shared<SensorArgs>();
  CLI::App* c = root.add_subcommand("sensor", "Run one smart edge sensor on image files, a video or an RGB-D folder");
  c->add_option("--input", a->inputs, "sim (simulated sensors over ZeroMQ), image file(s), an image folder, a video, an RGB-D folder (color/, depth/) or an organised RGB-D cloud (.pcd)")->required();
  c->add_option("--out", a->out_dir, "Write overlay PNGs and poses.json here");
  c->add_option("--frames", a->max_frames, "At most this many frames (default: all; a video: 100)");
  c->add_option("--cloud-period", a->cloud_period, "Seconds between semantic clouds (default 1; 0: every frame with depth)")
      ->check(CLI::NonNegativeNumber);
  c->add_option("--skip", a->skip, "Video: start at this frame (the ones before are read and dropped)")->check(CLI::NonNegativeNumber);
  c->add_option("--models", a->models, "Directory of the converted networks (default: third_party/models)");
  c->add_option("--engine", a->engine, "Inference backend: auto, onnxruntime or opencv")
      ->check(CLI::IsMember({"auto", "onnxruntime", "opencv"}));
  c->add_option("--backend", a->backend_url, "Backend address tcp://HOST:PORT: publish every output, apply the feedback (any input)");
  c->add_option("--id", a->sim.ids, "--input sim: camera id(s) to run (default: all of the rig); real input: this sensor's rig id (default sensor)");
  c->add_option("--rig", a->sim.rig, "--input sim: sim or sim:C (the simulated hall with 20 or C cameras); real input: a rig file whose camera --id gives this sensor's intrinsics and extrinsics");
  c->add_option("--persons", a->sim.persons, "--input sim: people in the simulated scene");
  c->add_option("--seed", a->sim.seed, "--input sim: scene seed (the backend's and all sensors' must agree)");
  c->add_option("--duration", a->sim.duration, "--input sim: seconds to run (0: until SIGINT/SIGTERM)");
  c->add_option("--curve-key", a->sim.curve_key, "With --backend: this sensor's CURVE key file");
  c->add_option("--ready-file", a->sim.ready_file, "--input sim: create this file once the first pose lists are published");
  c->add_option("--server-key", a->sim.server_key, "With --backend: the backend's public key file");
  c->add_option("--realtime", a->realtime, kRealtimeHelp);
  c->add_flag("--json", a->json_out, "Print one JSON object with the results on stdout");
  c->callback([a] { run(*a); });
});

}  // namespace
}  // namespace edgescene::apps
