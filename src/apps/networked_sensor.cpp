#include "apps/networked_sensor.hpp"

#include <chrono>
#include <memory>
#include <thread>

namespace edgescene::apps {

namespace {
using Clock = std::chrono::system_clock;
Clock::time_point at(std::int64_t ns) { return Clock::time_point(std::chrono::duration_cast<Clock::duration>(std::chrono::nanoseconds(ns))); }
std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
}
}  // namespace

SimSensorReport run_sim_sensors(const DemoWorld& world, const SimSensorRunOptions& o) {
  std::vector<int> cams = o.cameras;
  if (cams.empty())
    for (int i = 0; i < static_cast<int>(world.rig.size()); ++i) cams.push_back(i);
  net::Context ctx;
  std::vector<std::unique_ptr<net::SensorLink>> links;
  std::vector<net::Subscriber*> subs;
  for (int c : cams) {
    links.push_back(std::make_unique<net::SensorLink>(ctx, world.rig.cameras[c].id, o.link));
    subs.push_back(&links.back()->feedback_socket());
  }
  const auto period_ns = static_cast<std::int64_t>(1e9 / world.options.rate);
  const std::int64_t start = now_ns();
  const std::int64_t warm_end = start + static_cast<std::int64_t>(o.warmup_s * 1e9);
  const std::int64_t end = o.duration_s > 0 ? warm_end + static_cast<std::int64_t>(o.duration_s * 1e9) : INT64_MAX;
  std::vector<std::int64_t> next_cloud(links.size(), start);
  bool warmed = o.warmup_s <= 0;
  SimSensorReport report;
  int k = world.scene->frame_index(now_ns()) + 1;
  while (!(o.stop && *o.stop) && now_ns() < end) {
    std::this_thread::sleep_until(at(frame_due_ns(world, k)));
    if (!warmed && now_ns() >= warm_end) {
      for (auto& l : links) l->clear_round_trips();
      warmed = true;
    }
    const sim::SceneFrame f = world.scene->frame(k);
    std::vector<Stamp> awaiting(links.size());
    int outstanding = 0;
    for (std::size_t i = 0; i < links.size(); ++i) {
      PoseView view = f.views[cams[i]];
      view.feedback_delay = links[i]->last_round_trip();
      if (links[i]->send(view)) awaiting[i] = view.stamp, ++outstanding;
    }
    // Collect feedback until the next frame is due. Clouds (encoding takes ~10 ms) go out once this
    // frame's feedback is in (or 10 ms passed), so that they never delay taking a feedback's arrival time;
    // each RGB-D sensor has its own phase in the cloud period, as independent sensors would.
    const std::int64_t next_due = frame_due_ns(world, k + 1);
    const std::int64_t cloud_after = now_ns() + 10'000'000;
    bool clouds_done = false;
    for (;;) {
      if (!clouds_done && (outstanding == 0 || now_ns() >= cloud_after)) {
        clouds_done = true;
        for (std::size_t i = 0; i < links.size(); ++i) {
          if (!world.clouds[cams[i]]) continue;
          const auto phase = static_cast<std::int64_t>(o.cloud_period_s * 1e9 * static_cast<double>(i) / links.size());
          if (now_ns() < next_cloud[i] + phase) continue;
          next_cloud[i] += static_cast<std::int64_t>(o.cloud_period_s * 1e9);
          SemanticCloud cloud = *world.clouds[cams[i]];
          cloud.stamp = f.views[cams[i]].stamp;
          links[i]->send(cloud);
        }
      }
      const std::int64_t left = next_due - now_ns();
      if (left <= 0) break;
      const int ready = net::Subscriber::wait_any(subs, static_cast<int>(std::max<std::int64_t>(1, left / 1'000'000)));
      if (ready < 0) continue;
      while (auto fb = links[ready]->poll_feedback(0))
        if (awaiting[ready] != 0 && fb->sensor_stamp == awaiting[ready]) awaiting[ready] = 0, --outstanding;
    }
    // Skip frames the machine could not publish on time (the sensor would drop camera frames too).
    const int due = world.scene->frame_index(now_ns());
    if (due > k + 1) report.late_ticks += due - k - 1;
    k = std::max(k + 1, due);
  }
  report.elapsed_s = to_seconds(now_ns() - std::max(start, warm_end));
  report.total_s = to_seconds(now_ns() - start);
  for (std::size_t i = 0; i < links.size(); ++i) {
    SimSensorReport::Sensor s;
    s.id = links[i]->id();
    s.rgbd = world.rig.cameras[cams[i]].kind == CameraKind::kRgbd;
    s.stats = links[i]->stats();
    s.bad_feedback = links[i]->feedback_stats().bad;
    s.lost_feedback = links[i]->feedback_stats().lost;
    s.round_trips_ms = links[i]->round_trips_ms();
    report.sensors.push_back(std::move(s));
  }
  return report;
}

}  // namespace edgescene::apps
