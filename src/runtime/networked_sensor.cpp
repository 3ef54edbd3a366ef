#include "runtime/networked_sensor.hpp"

#include <chrono>
#include <fstream>
#include <future>
#include <memory>
#include <thread>

#include "sensor/sensor_node.hpp"
#include "sensor/sensor_node_options.hpp"

namespace edgescene::runtime {

namespace {
using Clock = std::chrono::system_clock;
Clock::time_point at(std::int64_t ns) { return Clock::time_point(std::chrono::duration_cast<Clock::duration>(std::chrono::nanoseconds(ns))); }
std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
}
double ms_between(std::int64_t a, std::int64_t b) { return static_cast<double>(b - a) * 1e-6; }
}  // namespace

SimSensorReport run_sim_sensors(DemoWorld& world, const SimSensorRunOptions& o) {
  std::vector<int> cams = o.cameras;
  if (cams.empty())
    for (int i = 0; i < static_cast<int>(world.rig.size()); ++i) cams.push_back(i);
  net::Context ctx;
  std::vector<std::unique_ptr<net::SensorLink>> links;
  std::vector<net::Subscriber*> subs;
  std::vector<sensor::SensorNode> nodes;
  for (int c : cams) {
    links.push_back(std::make_unique<net::SensorLink>(ctx, world.rig.cameras[c].id, o.link));
    subs.push_back(&links.back()->feedback_socket());
    nodes.emplace_back(world.rig.cameras[c], o.sensor);
  }
  bool warmed = o.warmup_s <= 0;
  SimSensorReport report;
  double sim_ms = 0, sensor_ms = 0;
  int k = current_frame(world) + 1;
  std::vector<std::optional<SemanticCloud>> clouds(links.size());
  // Precomputed outputs: cache[j][i] is camera i's output of frame k0 + j, encoded once (restampable), with
  // its stamps relative to that frame's due time, so that it can be re-stamped onto any later frame: the
  // run then spends no time on rendering, the SensorNodes or encoding (a real sensor does those on its own
  // machine, before it publishes).
  struct Cached {
    net::Bytes poses, cloud;  // cloud empty: none this frame (or clouds off)
    double feedback_delay = -1;
    std::int64_t pose_offset = 0, cloud_offset = 0;
  };
  std::vector<std::vector<Cached>> cache;
  if (o.precompute_frames > 0) {
    for (int j = 0; j < o.precompute_frames; ++j) {
      const int kj = k + j;
      const sim::SimFrame f = render_frame(world, kj);
      auto& row = cache.emplace_back();
      for (std::size_t i = 0; i < links.size(); ++i) {
        Cached c;
        const sensor::SensorOutput out = nodes[i].process(f.views[cams[i]].frame);
        c.poses = net::encode_restampable(out.poses, o.link.codec);
        c.feedback_delay = out.poses.feedback_delay;
        c.pose_offset = out.poses.stamp - frame_due_ns(world, kj);
        if (out.cloud && world.options.clouds) {
          c.cloud = net::encode_restampable(*out.cloud, o.link.codec);
          c.cloud_offset = out.cloud->stamp - frame_due_ns(world, kj);
        }
        row.push_back(std::move(c));
      }
    }
    k = current_frame(world) + 1;  // precomputing took wall time: start at the frame due next
  }
  // The run (warm-up, measured part, totals) starts after any precomputation.
  const std::int64_t start = now_ns();
  const std::int64_t warm_end = start + static_cast<std::int64_t>(o.warmup_s * 1e9);
  const std::int64_t end = o.duration_s > 0 ? warm_end + static_cast<std::int64_t>(o.duration_s * 1e9) : INT64_MAX;

  std::vector<Stamp> awaiting(links.size());
  int outstanding = 0;
  std::vector<int> ready;
  // Applies every feedback that has arrived (waiting at most timeout_ms for the first). Real sensors
  // take feedback on arrival on their own CPUs; this thread stands in for 20 of them, so it drains
  // between the sensors' frames too, and always once per frame, also when the frame is late.
  const auto drain = [&](int timeout_ms) {
    if (!net::Subscriber::wait_ready(subs, timeout_ms, ready)) return;
    for (const int r : ready)
      while (auto fb = links[r]->poll_feedback(0)) {
        // Precomputed outputs do not depend on feedback: applying it would only add work on this thread,
        // which stands in for 20 sensors' own CPUs, between the other sensors' feedback arrivals.
        if (cache.empty()) nodes[r].apply(*fb, now_ns());  // the sensor's clock at arrival
        if (awaiting[r] != 0 && fb->sensor_stamp == awaiting[r]) awaiting[r] = 0, --outstanding;
      }
  };
  // Live rendering runs one frame ahead on its own thread, beside this frame's SensorNodes (the
  // simulation stands in for the cameras, which capture while the sensors compute): a frame then costs
  // max(render, sensors) instead of their sum. Only this thread's render task touches the network.
  struct Rendered {
    sim::SimFrame frame;
    double ms = 0;
  };
  std::future<Rendered> ahead;
  int ahead_k = -1;
  const auto render_async = [&world](int kk) {
    return std::async(std::launch::async, [&world, kk] {
      const std::int64_t r0 = now_ns();
      sim::SimFrame fr = render_frame(world, kk);
      return Rendered{std::move(fr), ms_between(r0, now_ns())};
    });
  };
  while (!(o.stop && *o.stop) && now_ns() < end) {
    std::this_thread::sleep_until(at(frame_due_ns(world, k)));
    if (!warmed && now_ns() >= warm_end) {
      for (auto& l : links) l->clear_round_trips();
      warmed = true;
    }
    std::optional<sim::SimFrame> f;
    if (cache.empty()) {
      if (!ahead.valid() || ahead_k != k) {  // first frame, or the loop skipped past the frame rendered ahead
        if (ahead.valid()) ahead.get();
        ahead = render_async(k);
      }
      Rendered r = ahead.get();
      f = std::move(r.frame);
      sim_ms += r.ms;
      ahead_k = k + 1;
      ahead = render_async(ahead_k);
    }
    const std::int64_t t1 = now_ns();
    std::vector<std::pair<net::Bytes*, Stamp>> prepared_clouds(links.size(), {nullptr, 0});
    std::fill(awaiting.begin(), awaiting.end(), Stamp(0));
    outstanding = 0;
    for (std::size_t i = 0; i < links.size(); ++i) {
      if (!cache.empty()) {
        Cached& c = cache[static_cast<std::size_t>(report.frames) % cache.size()][i];
        const Stamp stamp = frame_due_ns(world, k) + c.pose_offset;
        const double delay = c.feedback_delay >= 0 ? c.feedback_delay : links[i]->last_round_trip();
        if (links[i]->send_prepared_poses(c.poses, stamp, delay)) awaiting[i] = stamp, ++outstanding;
        if (!c.cloud.empty()) prepared_clouds[i] = {&c.cloud, frame_due_ns(world, k) + c.cloud_offset};
        continue;
      }
      drain(0);  // feedback that came in while the previous sensors ran is this sensor's to use now
      sensor::SensorOutput out = nodes[i].process(f->views[cams[i]].frame);
      if (out.poses.feedback_delay < 0) out.poses.feedback_delay = links[i]->last_round_trip();
      if (links[i]->send(out.poses)) awaiting[i] = out.poses.stamp, ++outstanding;
      if (out.cloud && world.options.clouds) clouds[i] = std::move(out.cloud);
    }
    sensor_ms += ms_between(t1, now_ns());
    ++report.frames;
    if (report.frames == 1 && !o.ready_file.empty()) std::ofstream(o.ready_file) << "ready\n";
    // Collect feedback until the next frame is due. Clouds (encoding takes ~10 ms) go out once this
    // frame's feedback is in (or 10 ms passed), so that they never delay taking a feedback's arrival time.
    const std::int64_t next_due = frame_due_ns(world, k + 1);
    const std::int64_t cloud_after = now_ns() + 10'000'000;
    bool clouds_done = false;
    auto send_clouds = [&] {
      for (std::size_t i = 0; i < links.size(); ++i) {
        if (clouds[i]) links[i]->send(*clouds[i]), clouds[i].reset();
        if (auto [bytes, stamp] = prepared_clouds[i]; bytes) links[i]->send_prepared_cloud(*bytes, stamp);
        prepared_clouds[i] = {nullptr, 0};
      }
    };
    for (;;) {
      if (!clouds_done && (outstanding == 0 || now_ns() >= cloud_after)) {
        clouds_done = true;
        send_clouds();
      }
      const std::int64_t left = next_due - now_ns();
      if (left <= 0) {
        drain(0);  // late: take what has arrived before the next frame, do not wait
        break;
      }
      // One poll for all sockets, then every ready one drained (the backend answers all sensors at once).
      drain(static_cast<int>(std::max<std::int64_t>(1, left / 1'000'000)));
    }
    send_clouds();
    // Skip frames the machine could not render on time (a camera drops frames too): counted, reported.
    // One frame late, the frame rendered ahead is still taken (it is stamped for when it was due).
    const int due = current_frame(world);
    const int next = due == k + 2 && ahead_k == k + 1 ? k + 1 : std::max(k + 1, due);
    if (next > k + 1) report.late_ticks += next - k - 1;
    k = next;
  }
  if (ahead.valid()) ahead.get();
  report.elapsed_s = to_seconds(now_ns() - std::max(start, warm_end));
  report.total_s = to_seconds(now_ns() - start);
  report.sim_ms = report.frames ? sim_ms / report.frames : 0;
  report.sensor_ms = report.frames ? sensor_ms / report.frames : 0;
  for (std::size_t i = 0; i < links.size(); ++i) {
    SimSensorReport::Sensor s;
    s.id = links[i]->id();
    s.rgbd = world.rig.cameras[cams[i]].kind == CameraKind::kRgbd;
    s.stats = links[i]->stats();
    s.bad_feedback = links[i]->feedback_stats().bad;
    s.lost_feedback = links[i]->feedback_stats().lost;
    s.round_trips_ms = links[i]->round_trips_ms();
    s.loops = links[i]->loops();
    report.sensors.push_back(std::move(s));
  }
  return report;
}

}  // namespace edgescene::runtime
