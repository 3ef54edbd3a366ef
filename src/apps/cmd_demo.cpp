// `edgescene demo [--duration S] [--cameras C] [--persons P] [--seed S] [--port P] [--viewer-port V [--bind ADDR]
// [--viewer-token T]] [--mcap F] [--foxglove-port P] [--json]`: the main job on its embedded default — the sim layer's
// hall: 20 simulated smart edge sensors (4 RGB-D), each running the real SensorNode on the virtual network's outputs,
// watching 8 people, the backend and the viewer, all talking ZeroMQ over TCP on loopback, in one process (the sensors
// on one thread, the backend on another, the viewer's I/O on a third). Prints where to open the viewer, progress, and
// at the end (Ctrl-C or --duration) a summary: per-sensor bandwidth vs the raw RGB-D video, loop latency percentiles,
// reprojection error and MPJPE vs the simulator's truth.
#include <chrono>
#include <iostream>
#include <mutex>
#include <thread>

#include "apps/command.hpp"
#include "runtime/live_backend.hpp"
#include "runtime/loop_metrics.hpp"
#include "runtime/networked_sensor.hpp"
#include "apps/output.hpp"
#include "sim/closed_loop.hpp"

namespace edgescene::apps {
using namespace edgescene::runtime;
namespace {

struct DemoArgs {
  double duration = 0;
  int cameras = 20, persons = 8, port = 5555, viewer_port = 8080;
  std::string mcap;
  int foxglove_port = -1;
  std::uint64_t seed = 1;
  std::string viewer_bind = "127.0.0.1", viewer_token;
  bool json_out = false;
};

LiveBackendOptions backend_options(const DemoArgs& a) {
  LiveBackendOptions options;
  options.service.listen = "tcp://127.0.0.1:" + std::to_string(a.port);
  options.viewer_port = a.viewer_port;
  options.mcap = a.mcap;
  options.foxglove_port = a.foxglove_port;
  options.viewer_bind = a.viewer_bind;
  options.viewer_token = a.viewer_token;
  return options;
}

/// Progress on stderr until Ctrl-C or --duration.
void watch(const DemoArgs& a, const LiveBackend& backend) {
  const auto t0 = std::chrono::steady_clock::now();
  while (!stop_requested()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (a.duration > 0 && t >= a.duration) break;
    const viewer::Status s = backend.status();
    int connected = 0;
    for (const auto& x : s.sensors) connected += x.connected;
    const std::string lat = s.latency_p99_ms >= 0 ? fmt(s.latency_p50_ms, 2) + "/" + fmt(s.latency_p99_ms, 2) : "—";
    progress("demo: " + std::to_string(connected) + " sensors, " + fmt(s.fused_hz, 1) + " sets/s, latency p50/p99 " +
                 lat + " ms, " + std::to_string(s.voxels) + " voxels, s",
             static_cast<long>(t), static_cast<long>(a.duration));
  }
}

void print_text(const DemoArgs& a, const nlohmann::json& j) {
  auto v = [&](const nlohmann::json& x) { return x.is_number() ? fmt(x.get<double>(), 2) : std::string("—"); };
  std::cerr << '\n';
  print_table({"figure", "value"},
              {{"sensors (RGB-D + RGB)", std::to_string(a.cameras)},
               {"frames published / late (skipped)",
                std::to_string(j["frames"].get<long>()) + " / " + std::to_string(j["late_frames"].get<long>())},
               {"achieved rate (Hz, target 30)", v(j["achieved_hz"])},
               {"sim render ms / frame (all cameras)", v(j["sim_ms_per_frame"])},
               {"SensorNode ms / frame (all sensors)", v(j["sensor_ms_per_frame"])},
               {"bandwidth per RGB-D sensor (kB/s)", v(j["bandwidth_kBps"]["rgbd"])},
               {"bandwidth per RGB sensor (kB/s)", v(j["bandwidth_kBps"]["rgb"])},
               {"raw 848x480 RGB-D video (kB/s)", v(j["raw_rgbd_kBps"])},
               {"RGB-D sensor / raw video (%)", v(j["rgbd_fraction_of_raw_pct"])},
               {"loop latency p50 (ms)", v(j["p50_ms"])},
               {"loop latency p99 (ms)", v(j["p99_ms"])},
               {"MPJPE (mm)", v(j["accuracy"]["mpjpe_mm"])},
               {"reprojection error (px)", v(j["accuracy"]["reproj_px"])},
               {"people found (%)", v(j["accuracy"]["detected_pct"])},
               {"messages lost / bad", std::to_string(j["backend"].value("lost", 0L)) + " / " +
                                           std::to_string(j["backend"].value("bad", 0L))}});
}

void run(const DemoArgs& a) {
  install_stop_signals();
  std::cerr << "demo: building the simulated hall (" << a.cameras << " sensors, " << a.persons << " people)…\n";
  DemoWorldOptions world_options;
  world_options.cameras = a.cameras;
  world_options.persons = a.persons;
  world_options.seed = a.seed;
  DemoWorld world = make_demo_world(world_options);
  const map::VoxelMap prior = sim::make_prior_map(world.network->scene());  // the viewer shows it dimmed
  const LiveBackendOptions live_options = backend_options(a);
  LiveBackend backend(world.rig, live_options, &prior);
  TruthMetrics truth(world, 2.0);
  std::mutex truth_mutex;
  backend.on_result([&](const pose3d::PoseFrameResult& r) {
    std::lock_guard lock(truth_mutex);
    truth.add(r);
  });
  backend.start();
  if (backend.viewer_port() >= 0) std::cerr << "demo: open the viewer at " << backend.viewer_url() << '\n';
  if (!backend.foxglove_url().empty()) std::cerr << "demo: Foxglove at " << backend.foxglove_url() << '\n';
  std::atomic<bool> stop{false};
  SimSensorRunOptions sensor_options;
  sensor_options.duration_s = 0;
  sensor_options.warmup_s = 2;
  sensor_options.stop = &stop;
  sensor_options.link.backend = live_options.service.listen;
  SimSensorReport report;
  std::thread sensors([&] { report = run_sim_sensors(world, sensor_options); });
  watch(a, backend);
  stop = true;
  sensors.join();
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // the last feedback in flight
  backend.stop();
  nlohmann::json j = loop_report(report);
  j["sensors"] = a.cameras;
  j["persons"] = a.persons;
  {
    std::lock_guard lock(truth_mutex);
    j["accuracy"] = truth.json();
  }
  j["backend"] = backend.summary();
  if (a.json_out)
    print_json(j);
  else
    print_text(a, j);
}

const CommandRegistrar reg([](CLI::App& root) {
  auto a = std::make_shared<DemoArgs>();
  CLI::App* cmd = root.add_subcommand("demo", "Simulated sensor network + backend + live viewer, one command");
  cmd->add_option("--duration", a->duration, "Seconds to run (0: until Ctrl-C)");
  cmd->add_option("--cameras", a->cameras, "Simulated sensors in the hall (one in five RGB-D)");
  cmd->add_option("--persons", a->persons, "People walking in the hall");
  cmd->add_option("--seed", a->seed, "Scene seed");
  cmd->add_option("--port", a->port, "Backend listen port on loopback (outputs on port + 1)")
      ->check(CLI::Range(1, 65534));
  cmd->add_option("--viewer-port", a->viewer_port, "Viewer HTTP + WebSocket port (0: any free port, -1: no viewer)")
      ->check(CLI::Range(-1, 65535));
  cmd->add_option("--bind,--viewer-bind", a->viewer_bind, kViewerBindHelp);
  cmd->add_option("--viewer-token", a->viewer_token, kViewerTokenHelp)->envname("EDGESCENE_VIEWER_TOKEN");
  cmd->add_option("--mcap", a->mcap, "Record the run as MCAP (ROS 2 messages; docs/interop.md)");
  cmd->add_option("--foxglove-port", a->foxglove_port, kFoxglovePortHelp)->check(CLI::Range(-1, 65535));
  cmd->add_flag("--json", a->json_out, "Print one JSON object on stdout");
  cmd->callback([a] { run(*a); });
});

}  // namespace
}  // namespace edgescene::apps
