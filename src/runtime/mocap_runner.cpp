#include "runtime/mocap_runner.hpp"

#include <time.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>

#include "eval/metrics/reprojection.hpp"
#include "io/poses3d_jsonl.hpp"
#include "io/skeleton_overlay.hpp"
#include "io/trc_writer.hpp"
#include "io/video_reader.hpp"
#include "runtime/mocap_metrics.hpp"
#include "sensor/centernet_detector.hpp"
#include "sensor/movenet_pose.hpp"
#include "sensor/pose_model.hpp"
#include "sensor/sensor_node.hpp"

namespace edgescene::runtime {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using clock_type = std::chrono::steady_clock;

/// CPU time of the whole process (every thread, ONNX Runtime's included), ms: unlike wall time, it
/// does not grow with the other work on a shared machine.
double process_cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return 1e3 * double(t.tv_sec) + 1e-6 * double(t.tv_nsec);
}

double ms_since(clock_type::time_point t0) {
  return std::chrono::duration<double, std::milli>(clock_type::now() - t0).count();
}

json number_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

struct CameraRun {
  io::VideoReader reader;
  sensor::SensorNode node;
  std::optional<Feedback> pending;  ///< the last frame set's feedback, applied before the next frame
};

/// Milliseconds per frame set, summed over the run.
struct Totals {
  double decode = 0, cnn = 0, sensor_other = 0, backend = 0, outputs = 0, wall = 0;
  double pose = 0;  ///< the pose network's part of cnn
};

/// Process CPU ms spent in the pose network's calls and the crops it ran, over all cameras.
struct PoseCpuTally {
  double cpu_ms = 0;
  long crops = 0;
};

/// The pose network with its CPU time counted (the tally is the run's; single-threaded caller).
class CpuCountedPose final : public sensor::PoseEstimator {
 public:
  CpuCountedPose(std::unique_ptr<sensor::PoseEstimator> inner, std::shared_ptr<PoseCpuTally> tally)
      : inner_(std::move(inner)), tally_(std::move(tally)) {}
  std::vector<sensor::JointHeatmaps> estimate(const ImageU8& rgb, const std::vector<Eigen::Vector4d>& boxes) override {
    const double t0 = process_cpu_ms();
    auto maps = inner_->estimate(rgb, boxes);
    tally_->cpu_ms += process_cpu_ms() - t0;
    tally_->crops += long(boxes.size());
    return maps;
  }

 private:
  std::unique_ptr<sensor::PoseEstimator> inner_;
  std::shared_ptr<PoseCpuTally> tally_;
};

sensor::SensorModels make_models(const MocapOptions& o, const std::shared_ptr<PoseCpuTally>& tally) {
  sensor::SensorModels m;
  sensor::CenterNetOptions det;
  det.model = sensor::model_file(o.models_dir, "centernet", o.engine.backend);
  det.engine = o.engine;
  m.detector = std::make_unique<sensor::CenterNetDetector>(det);
  m.pose = std::make_unique<CpuCountedPose>(
      std::make_unique<sensor::MoveNetPose>(sensor::movenet_options(o.models_dir, o.pose_model, o.engine)), tally);
  return m;
}

std::vector<std::string> joint_names() {
  std::vector<std::string> n;
  for (int j = 0; j < kNumJoints; ++j) n.emplace_back(joint_name(j));
  return n;
}

/// P<id>.trc for every track: one row per frame from its first to its last, empty cells where absent.
json write_tracks(const fs::path& dir, const std::map<int, TrackHistory>& tracks, const std::vector<Stamp>& stamps,
                  double fps) {
  json files = json::array();
  io::TrcOptions o;
  o.data_rate = fps;
  for (const auto& [id, t] : tracks) {
    std::vector<io::TrcRow> rows;
    for (long k = t.first(); k <= t.last(); ++k) {
      io::TrcRow r;
      r.frame = k + 1;
      r.time_s = to_seconds(stamps[static_cast<std::size_t>(k)] - stamps.front());
      r.markers.assign(kNumJoints, std::nullopt);
      if (const auto it = t.frames.find(k); it != t.frames.end())
        for (int j = 0; j < kNumJoints; ++j) r.markers[j] = it->second[j];
      rows.push_back(std::move(r));
    }
    std::string name = "P";  // appended, not "P" + …: GCC 12 warns (-Wrestrict) on that here
    name += std::to_string(id) + ".trc";
    io::write_trc(dir / name, joint_names(), rows, o);
    files.push_back(name);
  }
  return files;
}

/// One run: the cameras' videos and sensors, the backend, what is measured and written.
class MocapRun {
 public:
  MocapRun(const Rig& rig, const std::vector<fs::path>& videos, const MocapOptions& o)
      : rig_(rig), videos_(videos), o_(o), backend_(rig, o.backend) {
    for (std::size_t c = 0; c < rig.size(); ++c) open_camera(c);
    if (o.max_frames > 0) expected_ = expected_ ? std::min(expected_, o.max_frames) : o.max_frames;
    if (!o.out_dir.empty()) {
      fs::create_directories(o.out_dir);
      if (o.overlays) fs::create_directories(o.out_dir / "overlays");
      jsonl_.open(o.out_dir / "poses3d.jsonl", std::ios::binary | std::ios::trunc);
      if (!jsonl_) throw std::runtime_error((o.out_dir / "poses3d.jsonl").string() + ": cannot open for writing");
    }
    ropt_.skip_occluded = true;  // joints re-added from feedback are not the view's own detections
    ropt_.keep_samples = true;
  }

  void run() {
    for (long k = 0; o_.max_frames <= 0 || k < o_.max_frames; ++k) {
      const auto t0 = clock_type::now();
      std::vector<sensor::SensorFrame> frames;
      if (!read_frame_set(k, frames)) break;
      process(k, frames);
      tot_.wall += ms_since(t0);
      if (o_.progress) o_.progress(k + 1, expected_);
    }
    if (stamps_.empty()) throw std::runtime_error("mocap: no frame could be read from " + videos_.front().string());
  }

  json summary();

 private:
  void warn(const std::string& s) const {
    if (o_.warn) o_.warn(s);
  }

  void open_camera(std::size_t c) {
    io::VideoReader reader(videos_[c]);
    const Camera& cam = rig_.cameras[c];
    if (reader.width() != cam.image_size.x() || reader.height() != cam.image_size.y())
      throw std::runtime_error(videos_[c].string() + ": the video is " + std::to_string(reader.width()) + "x" +
                               std::to_string(reader.height()) + ", the calibration's camera '" + cam.id + "' " +
                               std::to_string(cam.image_size.x()) + "x" + std::to_string(cam.image_size.y()));
    if (reader.frame_count() > 0)
      expected_ = expected_ ? std::min(expected_, reader.frame_count()) : reader.frame_count();
    cams_.push_back({std::move(reader), sensor::SensorNode(cam, o_.sensor, make_models(o_, pose_cpu_)), std::nullopt});
  }

  /// Frame k of every video; false (with a notice when the videos differ in length) when one has ended.
  bool read_frame_set(long k, std::vector<sensor::SensorFrame>& frames) {
    const auto t0 = clock_type::now();
    frames.resize(cams_.size());
    for (std::size_t c = 0; c < cams_.size(); ++c) {
      io::VideoFrame vf;
      if (!cams_[c].reader.read(vf)) {
        tot_.decode += ms_since(t0);
        report_end(k, cams_[c].reader);
        return false;
      }
      frames[c] = {rig_.cameras[c].id, vf.stamp, std::move(vf.rgb), {}, {}};
    }
    tot_.decode += ms_since(t0);
    stamps_.push_back(frames[0].stamp);
    return true;
  }

  void report_end(long k, const io::VideoReader& r) {
    if (r.frame_count() > r.frames_read())
      warn(r.path().string() + ": no frame after " + std::to_string(r.frames_read()) + " of the " +
           std::to_string(r.frame_count()) + " it announces (truncated or corrupt?)");
    long longest = 0;
    for (const CameraRun& cr : cams_) longest = std::max(longest, cr.reader.frame_count());
    if (longest <= k) return;
    stop_reason_ = r.path().filename().string() + " ended (the shortest video)";
    warn("stopping after " + std::to_string(k) + " frames: " + stop_reason_ + "; the longest announces " +
         std::to_string(longest));
  }

  /// Every sensor (after its pending feedback), every view through the backend, then the outputs.
  void process(long k, const std::vector<sensor::SensorFrame>& frames) {
    std::vector<PoseView> views(cams_.size());
    std::optional<pose3d::PoseFrameResult> result;
    for (std::size_t c = 0; c < cams_.size(); ++c) {
      if (cams_[c].pending) cams_[c].node.apply(*cams_[c].pending, frames[c].stamp), cams_[c].pending.reset();
      auto t0 = clock_type::now();
      sensor::SensorOutput out = cams_[c].node.process(frames[c]);
      const double sensor_ms = ms_since(t0), cnn_ms = out.timings.detect_ms + out.timings.pose_ms;
      tot_.cnn += cnn_ms;
      tot_.pose += out.timings.pose_ms;
      tot_.sensor_other += std::max(0.0, sensor_ms - cnn_ms);
      views[c] = std::move(out.poses);
      if (o_.on_view) o_.on_view(views[c]);
      t0 = clock_type::now();
      if (auto r = backend_.push(views[c])) result = std::move(r);
      tot_.backend += ms_since(t0);
    }
    std::vector<Person3D> persons;
    if (result) {
      for (std::size_t c = 0; c < cams_.size() && c < result->feedback.size(); ++c)
        cams_[c].pending = result->feedback[c];
      tot_.backend += backend_.refresh_occlusion();
      persons = result->fused.persons;
      if (o_.on_result) o_.on_result(*result);
    } else {
      ++frames_without_result_;
    }
    const auto t0 = clock_type::now();
    record(k, frames, views, persons);
    tot_.outputs += ms_since(t0);
  }

  void record(long k, const std::vector<sensor::SensorFrame>& frames, const std::vector<PoseView>& views,
              const std::vector<Person3D>& persons) {
    reproj_.add(eval::reprojection_error(rig_, views, persons, ropt_));
    for (const Person3D& p : persons) {
      TrackHistory& t = tracks_[p.id];
      t.id = p.id;
      auto& joints = t.frames[k];
      for (int j = 0; j < kNumJoints; ++j)
        if (p.joints[j].valid()) joints[j] = p.joints[j].pos;
    }
    if (jsonl_) jsonl_ << io::poses3d_line(k, frames[0].stamp, persons) << '\n';
    if (!o_.overlays || o_.out_dir.empty()) return;
    for (std::size_t c = 0; c < cams_.size(); ++c) {
      char name[96];
      std::snprintf(name, sizeof name, "%s_%05ld.png", rig_.cameras[c].id.c_str(), k);
      io::write_skeleton_overlay(o_.out_dir / "overlays" / name, frames[c].rgb, rig_.cameras[c], persons, views[c]);
    }
  }

  const Rig& rig_;
  const std::vector<fs::path>& videos_;
  const MocapOptions& o_;
  std::vector<CameraRun> cams_;
  BackendNode backend_;
  long expected_ = 0;
  std::ofstream jsonl_;
  eval::ReprojectionOptions ropt_;
  eval::ReprojectionStats reproj_;
  std::map<int, TrackHistory> tracks_;
  std::vector<Stamp> stamps_;
  Totals tot_;
  std::shared_ptr<PoseCpuTally> pose_cpu_ = std::make_shared<PoseCpuTally>();
  long frames_without_result_ = 0;
  std::string stop_reason_ = "end of the videos";
};

json MocapRun::summary() {
  // The longest track (ties: the smaller id) gives the summary's bone_cv.
  const TrackHistory* longest = nullptr;
  json track_list = json::array();
  for (const auto& [id, t] : tracks_) {
    if (!longest || t.frames.size() > longest->frames.size()) longest = &t;
    track_list.push_back({{"id", id},
                          {"frames", t.frames.size()},
                          {"first_frame", t.first()},
                          {"last_frame", t.last()},
                          {"bone_cv", number_or_null(bone_cv(t))},
                          {"max_pelvis_step_m", max_pelvis_step(t)}});
  }
  json files = json::array();
  if (!o_.out_dir.empty()) {
    jsonl_.close();
    files = write_tracks(o_.out_dir, tracks_, stamps_, cams_[0].reader.fps());
  }
  json cameras = json::array();
  for (std::size_t c = 0; c < cams_.size(); ++c)
    cameras.push_back({{"id", rig_.cameras[c].id},
                       {"video", videos_[c].string()},
                       {"feedback_used", cams_[c].node.counters().feedback_used}});
  const double nf = static_cast<double>(stamps_.size());
  return {
      {"frames", stamps_.size()},
      {"cameras", cameras},
      {"fps", cams_[0].reader.fps()},
      {"pose_model", o_.pose_model},
      {"stopped", stop_reason_},
      {"joint_names", joint_names()},
      {"tracks", track_list},
      {"trc_files", files},
      {"frames_without_result", frames_without_result_},
      {"reproj_px",
       {{"median", number_or_null(quantile(reproj_.samples_px, 0.5))},
        {"p90", number_or_null(quantile(reproj_.samples_px, 0.9))},
        {"samples", reproj_.samples_px.size()},
        {"persons_2d", reproj_.persons_2d},
        {"persons_2d_associated", reproj_.associated}}},
      {"bone_cv", number_or_null(longest ? bone_cv(*longest) : std::numeric_limits<double>::quiet_NaN())},
      {"ms_per_frame", tot_.wall / nf},
      {"ms_split",
       {{"cnn", tot_.cnn / nf},
        {"sensor_other", tot_.sensor_other / nf},
        {"backend", tot_.backend / nf},
        {"decode", tot_.decode / nf},
        {"outputs", tot_.outputs / nf},
        {"pose", tot_.pose / nf}}},
      {"pose_ms_per_crop", pose_cpu_->crops ? json(tot_.pose / double(pose_cpu_->crops)) : json(nullptr)},
      {"pose_crops", pose_cpu_->crops},
      {"pose_cpu_ms_per_crop", pose_cpu_->crops ? json(pose_cpu_->cpu_ms / double(pose_cpu_->crops)) : json(nullptr)}};
}

}  // namespace

json run_mocap(const Rig& rig, const std::vector<fs::path>& videos, const MocapOptions& options) {
  if (videos.size() != rig.size()) throw std::invalid_argument("run_mocap: one video per rig camera");
  MocapRun run(rig, videos, options);
  run.run();
  return run.summary();
}

}  // namespace edgescene::runtime
