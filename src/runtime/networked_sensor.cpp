#include "runtime/networked_sensor.hpp"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <future>
#include <memory>
#include <optional>
#include <thread>

#include "sensor/sensor_node.hpp"
#include "sensor/sensor_node_options.hpp"

namespace edgescene::runtime {

namespace {
using Clock = std::chrono::system_clock;
Clock::time_point at(std::int64_t ns) {
  return Clock::time_point(std::chrono::duration_cast<Clock::duration>(std::chrono::nanoseconds(ns)));
}
double ms_between(std::int64_t a, std::int64_t b) { return static_cast<double>(b - a) * 1e-6; }

/// One camera's output of a frame rendered before the run, encoded once (restampable), with its stamps
/// relative to that frame's due time, so that it can be re-stamped onto any later frame: the run then
/// spends no time on rendering, the SensorNodes or encoding (a real sensor does those on its own
/// machine, before it publishes).
struct CachedOutput {
  net::Bytes poses, cloud;  // cloud empty: none this frame (or clouds off)
  double feedback_delay = -1;
  std::int64_t pose_offset = 0, cloud_offset = 0;
};

struct RenderedFrame {
  sim::SimFrame frame;
  double ms = 0;
};

/// The simulated sensors' loop on the shared frame clock (see the header).
class SimSensorLoop {
 public:
  SimSensorLoop(DemoWorld& world, const SimSensorRunOptions& options) : world_(world), options_(options) {
    cameras_ = options.cameras;
    if (cameras_.empty())
      for (int i = 0; i < static_cast<int>(world.rig.size()); ++i) cameras_.push_back(i);
    NetworkedSensorOptions sensor_options;
    sensor_options.link = options.link;
    // Precomputed outputs do not depend on feedback: applying it would only add work on this thread,
    // which stands in for 20 sensors' own CPUs, between the other sensors' feedback arrivals.
    sensor_options.apply_feedback = options.precompute_frames <= 0;
    sensors_.reserve(cameras_.size());
    for (int c : cameras_)
      sensors_.emplace_back(context_, sensor::SensorNode(world.rig.cameras[c], options.sensor), sensor_options);
    for (NetworkedSensor& s : sensors_) feedback_sockets_.push_back(&s.feedback_socket());
    clouds_.resize(sensors_.size());
    prepared_clouds_.assign(sensors_.size(), {nullptr, 0});
  }

  SimSensorReport run() {
    int k = current_frame(world_) + 1;
    if (options_.precompute_frames > 0) {
      precompute(k);
      k = current_frame(world_) + 1;  // precomputing took wall time: start at the frame due next
    }
    // The run (warm-up, measured part, totals) starts after any precomputation.
    const std::int64_t start = system_clock_ns();
    const std::int64_t warm_end = start + static_cast<std::int64_t>(options_.warmup_s * 1e9);
    const std::int64_t end =
        options_.duration_s > 0 ? warm_end + static_cast<std::int64_t>(options_.duration_s * 1e9) : INT64_MAX;
    bool warmed = options_.warmup_s <= 0;
    while (!(options_.stop && *options_.stop) && system_clock_ns() < end) {
      std::this_thread::sleep_until(at(frame_due_ns(world_, k)));
      if (!warmed && system_clock_ns() >= warm_end) {
        for (NetworkedSensor& s : sensors_) s.link().clear_round_trips();
        warmed = true;
      }
      publish_frame(k, cache_.empty() ? std::optional<sim::SimFrame>(take_rendered(k)) : std::nullopt);
      collect_feedback_until(frame_due_ns(world_, k + 1));
      send_clouds();
      k = next_frame(k);
    }
    if (ahead_.valid()) ahead_.get();
    return finish(start, warm_end);
  }

 private:
  DemoWorld& world_;
  const SimSensorRunOptions& options_;
  std::vector<int> cameras_;
  net::Context context_;
  std::vector<NetworkedSensor> sensors_;
  std::vector<net::Subscriber*> feedback_sockets_;
  std::vector<int> ready_sockets_;
  std::vector<std::vector<CachedOutput>> cache_;      ///< cache_[j][i]: sensor i's output of precomputed frame j
  std::vector<std::optional<SemanticCloud>> clouds_;  ///< this frame's clouds, sent once its feedback is in
  std::vector<std::pair<net::Bytes*, Stamp>> prepared_clouds_;  ///< the same for precomputed outputs
  std::future<RenderedFrame> ahead_;
  int ahead_frame_ = -1;
  SimSensorReport report_;
  double sim_ms_ = 0, sensor_ms_ = 0;

  void precompute(int first_frame) {
    for (int j = 0; j < options_.precompute_frames; ++j) {
      const int frame_index = first_frame + j;
      const sim::SimFrame frame = render_frame(world_, frame_index);
      const Stamp due = frame_due_ns(world_, frame_index);
      auto& row = cache_.emplace_back();
      for (std::size_t i = 0; i < sensors_.size(); ++i) {
        CachedOutput cached;
        const sensor::SensorOutput out = sensors_[i].node().process(frame.views[cameras_[i]].frame);
        cached.poses = net::encode_restampable(out.poses, options_.link.codec);
        cached.feedback_delay = out.poses.feedback_delay;
        cached.pose_offset = out.poses.stamp - due;
        if (out.cloud && world_.options.clouds) {
          cached.cloud = net::encode_restampable(*out.cloud, options_.link.codec);
          cached.cloud_offset = out.cloud->stamp - due;
        }
        row.push_back(std::move(cached));
      }
    }
  }

  // Applies every feedback that has arrived (waiting at most timeout_ms for the first). Real sensors
  // take feedback on arrival on their own CPUs; this thread stands in for 20 of them, so it drains
  // between the sensors' frames too, and always once per frame, also when the frame is late.
  void drain_feedback(int timeout_ms) {
    if (!net::Subscriber::wait_ready(feedback_sockets_, timeout_ms, ready_sockets_)) return;
    for (const int r : ready_sockets_) sensors_[static_cast<std::size_t>(r)].take_feedback(0);
  }

  // Live rendering runs one frame ahead on its own thread, beside this frame's SensorNodes (the
  // simulation stands in for the cameras, which capture while the sensors compute): a frame then costs
  // max(render, sensors) instead of their sum. Only this thread's render task touches the network.
  std::future<RenderedFrame> render_async(int frame_index) {
    return std::async(std::launch::async, [&world = world_, frame_index] {
      const std::int64_t r0 = system_clock_ns();
      sim::SimFrame frame = render_frame(world, frame_index);
      return RenderedFrame{std::move(frame), ms_between(r0, system_clock_ns())};
    });
  }

  sim::SimFrame take_rendered(int k) {
    if (!ahead_.valid() || ahead_frame_ != k) {  // first frame, or the loop skipped past the frame rendered ahead
      if (ahead_.valid()) ahead_.get();
      ahead_ = render_async(k);
    }
    RenderedFrame rendered = ahead_.get();
    sim_ms_ += rendered.ms;
    ahead_frame_ = k + 1;
    ahead_ = render_async(ahead_frame_);
    return std::move(rendered.frame);
  }

  /// Every sensor's pose list of frame k out (rendered, or precomputed and re-stamped); clouds kept for later.
  void publish_frame(int k, const std::optional<sim::SimFrame>& frame) {
    const std::int64_t t1 = system_clock_ns();
    for (std::size_t i = 0; i < sensors_.size(); ++i) {
      NetworkedSensor& sensor = sensors_[i];
      if (!cache_.empty()) {
        CachedOutput& cached = cache_[static_cast<std::size_t>(report_.frames) % cache_.size()][i];
        sensor.publish_prepared_poses(cached.poses, frame_due_ns(world_, k) + cached.pose_offset,
                                      cached.feedback_delay);
        if (!cached.cloud.empty()) prepared_clouds_[i] = {&cached.cloud, frame_due_ns(world_, k) + cached.cloud_offset};
        continue;
      }
      drain_feedback(0);  // feedback that came in while the previous sensors ran is this sensor's to use now
      sensor::SensorOutput out = sensor.process_and_publish(frame->views[cameras_[i]].frame);
      if (out.cloud && world_.options.clouds) clouds_[i] = std::move(out.cloud);
    }
    sensor_ms_ += ms_between(t1, system_clock_ns());
    ++report_.frames;
    if (report_.frames == 1 && !options_.ready_file.empty()) std::ofstream(options_.ready_file) << "ready\n";
  }

  void send_clouds() {
    for (std::size_t i = 0; i < sensors_.size(); ++i) {
      if (clouds_[i]) sensors_[i].publish_cloud(*clouds_[i]), clouds_[i].reset();
      if (auto [bytes, stamp] = prepared_clouds_[i]; bytes) sensors_[i].publish_prepared_cloud(*bytes, stamp);
      prepared_clouds_[i] = {nullptr, 0};
    }
  }

  /// Collects feedback until the next frame is due. Clouds (encoding takes ~10 ms) go out once this
  /// frame's feedback is in (or 10 ms passed), so that they never delay taking a feedback's arrival time.
  void collect_feedback_until(std::int64_t next_due) {
    const std::int64_t cloud_after = system_clock_ns() + 10'000'000;
    bool clouds_done = false;
    for (;;) {
      const bool outstanding =
          std::any_of(sensors_.begin(), sensors_.end(), [](const NetworkedSensor& s) { return s.awaiting_feedback(); });
      if (!clouds_done && (!outstanding || system_clock_ns() >= cloud_after)) {
        clouds_done = true;
        send_clouds();
      }
      const std::int64_t left = next_due - system_clock_ns();
      if (left <= 0) {
        drain_feedback(0);  // late: take what has arrived before the next frame, do not wait
        return;
      }
      // One poll for all sockets, then every ready one drained (the backend answers all sensors at once).
      drain_feedback(static_cast<int>(std::max<std::int64_t>(1, left / 1'000'000)));
    }
  }

  // Skips frames the machine could not render on time (a camera drops frames too): counted, reported.
  // One frame late, the frame rendered ahead is still taken (it is stamped for when it was due).
  int next_frame(int k) {
    const int due = current_frame(world_);
    const int next = due == k + 2 && ahead_frame_ == k + 1 ? k + 1 : std::max(k + 1, due);
    if (next > k + 1) report_.late_ticks += next - k - 1;
    return next;
  }

  SimSensorReport finish(std::int64_t start, std::int64_t warm_end) {
    const std::int64_t now = system_clock_ns();
    report_.elapsed_s = to_seconds(now - std::max(start, warm_end));
    report_.total_s = to_seconds(now - start);
    report_.sim_ms = report_.frames ? sim_ms_ / report_.frames : 0;
    report_.sensor_ms = report_.frames ? sensor_ms_ / report_.frames : 0;
    for (const NetworkedSensor& s : sensors_) report_.sensors.push_back(s.report());
    return std::move(report_);
  }
};

}  // namespace

SimSensorReport run_sim_sensors(DemoWorld& world, const SimSensorRunOptions& options) {
  return SimSensorLoop(world, options).run();
}

}  // namespace edgescene::runtime
