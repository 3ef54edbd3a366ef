// `edgescene bench latency [--sensors N] [--duration S] [--persons P] [--json]`: end-to-end loop latency
// (sensor publish → backend → feedback received, measured by each sensor on one steady clock, matched
// by the echoed stamp) and per-sensor bandwidth, N simulated sensors at 30 Hz over ZeroMQ TCP on
// loopback. No CNN runs (simulated detections): the figure is transport + backend. Without --sensors
// it runs N = 4, 20, 50.
#include <algorithm>
#include <iostream>
#include <thread>

#include "apps/command.hpp"
#include "runtime/realtime.hpp"
#include "runtime/live_backend.hpp"
#include "runtime/loop_metrics.hpp"
#include "apps/output.hpp"

namespace edgescene::apps {
using namespace edgescene::runtime;
namespace {

constexpr double kTargetP99Ms = 3.0;   // the loop-latency target at 20 sensors × 30 Hz
constexpr double kTargetRawPct = 1.0;  // the bandwidth target: ≤ 1 % of the raw RGB-D stream

struct LatencyArgs {
  int sensors = 0, persons = 8, port = 5655;
  int precompute = 90;  // frames of sensor output prepared before the run (3 s at 30 Hz); 0 = live
  double duration = 10, warmup = 2;
  int realtime = 0;    // SCHED_FIFO priority, 0 = off
  std::string mcap;    // record each run as MCAP (the file is overwritten per run)
  std::string record;  // every message the backend takes, for `replay` (the file is overwritten per run)
  bool json_out = false, no_clouds = false, deferred_occlusion = false;
};

nlohmann::json run_one(const LatencyArgs& a, int n) {
  DemoWorldOptions wo;
  wo.cameras = n;
  wo.persons = a.persons;
  wo.clouds = !a.no_clouds;
  std::cerr << "bench latency: " << n << " sensors, preparing the scene…\n";
  DemoWorld world = make_demo_world(wo);
  LiveBackendOptions bo;
  bo.node.pose.deferred_occlusion = a.deferred_occlusion;
  bo.service.listen = "tcp://127.0.0.1:" + std::to_string(a.port);
  bo.service.trace_loops = 1 << 18;  // every loop of a run (≈ 30 Hz × N × (warm-up + duration)) for the stage breakdown
  bo.mcap = a.mcap;
  bo.record = a.record;
  LiveBackend backend(world.rig, bo);
  // The pose pipeline's own stage timings of every fused frame set (what "fusion" in the breakdown is made of).
  auto timings = std::make_shared<std::vector<pose3d::StageTimings>>();
  backend.on_result([timings](const pose3d::PoseFrameResult& r) { timings->push_back(r.timings); });
  backend.start();
  SimSensorRunOptions so;
  so.duration_s = a.duration;
  so.warmup_s = a.warmup;
  so.precompute_frames = a.precompute;
  so.link.backend = bo.service.listen;
  std::cerr << "bench latency: " << n << " sensors × 30 Hz for " << a.warmup + a.duration << " s\n";
  const SimSensorReport report = run_sim_sensors(world, so);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  backend.stop();
  nlohmann::json j = loop_report(report);
  const nlohmann::json b = backend.summary();
  j["sensors"] = n;
  j["persons"] = a.persons;
  j["clouds"] = !a.no_clouds;
  j["backend_lost"] = b.value("lost", 0L);
  j["backend_bad"] = b.value("bad", 0L);
  j["output_dropped"] = b.value("output_dropped", 0L);
  j["clouds_superseded"] = b.value("clouds_superseded", 0L);  // waited while a newer cloud of its sensor came
  j["stale_views"] = b.value("stale_views", 0L);              // pose lists too late for their frame set
  j["clouds_integrated"] = b.value("clouds_integrated", 0L);
  j["max_cloud_gap_s"] = b.value("cloud_gap_max_s", 0.0);  // longest a sensor's clouds went without reaching the map
  // Sent (whole run) but never taken off the backend's socket before it stopped: still queued, or lost
  // with no later message to show the sequence gap. A backend that keeps up leaves ≈ 0 here.
  const long taken = b.value("received", 0L) + b.value("bad", 0L);
  j["not_received"] = std::max(0L, j["sent"].get<long>() - taken - j["backend_lost"].get<long>());
  j["dropped"] = j["dropped_at_sensor"].get<long>() + j["backend_lost"].get<long>() + j["feedback_lost"].get<long>() +
                 j["output_dropped"].get<long>() + j["clouds_superseded"].get<long>() + j["stale_views"].get<long>() +
                 j["not_received"].get<long>();
  j["fused_frames"] = b.value("fused_frames", 0L);
  j["backend"] = b;
  j["stages"] = stage_breakdown(report, backend.service().loop_traces());
  nlohmann::json ps = nlohmann::json::object();
  using T = pose3d::StageTimings;
  for (auto [name, field] : {std::pair{"sync", &T::sync_ms},
                             {"associate", &T::associate_ms},
                             {"triangulate", &T::triangulate_ms},
                             {"skeleton", &T::skeleton_ms},
                             {"track", &T::track_ms},
                             {"predict", &T::predict_ms},
                             {"feedback", &T::feedback_ms}}) {
    std::vector<double> v;
    for (const T& t : *timings) v.push_back(t.*field);
    ps[name] = {{"p50_ms", percentile(v, 0.5)}, {"p99_ms", percentile(v, 0.99)}};
  }
  j["stages"]["fusion_parts"] = ps;
  j["realtime_priority"] = a.realtime;  // 0 = the default time-sharing scheduler
  j["deferred_occlusion"] = a.deferred_occlusion;
  j["target_p99_ms"] = kTargetP99Ms;
  j["target_raw_pct"] = kTargetRawPct;
  return j;
}

void run(const LatencyArgs& a) {
  apply_realtime_option(a.realtime, "bench latency");
  std::vector<int> ns = a.sensors > 0 ? std::vector<int>{a.sensors} : std::vector<int>{4, 20, 50};
  nlohmann::json runs = nlohmann::json::array();
  for (int n : ns) runs.push_back(run_one(a, n));
  if (a.json_out) {
    print_json(a.sensors > 0 ? runs[0] : nlohmann::json{{"runs", runs}});
    return;
  }
  auto v = [](const nlohmann::json& x) { return x.is_number() ? fmt(x.get<double>(), 2) : std::string("—"); };
  std::vector<std::vector<std::string>> rows;
  for (const auto& r : runs)
    rows.push_back({std::to_string(r["sensors"].get<int>()), v(r["p50_ms"]), v(r["p99_ms"]), v(r["max_ms"]),
                    v(r["bandwidth_kBps"]["rgbd"]), v(r["bandwidth_kBps"]["rgb"]), v(r["rgbd_fraction_of_raw_pct"]),
                    std::to_string(r["dropped"].get<long>()), std::to_string(r["late_frames"].get<long>())});
  print_table({"sensors", "p50 ms", "p99 ms", "max ms", "RGB-D kB/s", "RGB kB/s", "% of raw", "dropped", "late frames"},
              rows);
  // Where the time goes, per run: each stage's p50 / p99 and its mean over the slowest 1 % of loops.
  std::vector<std::vector<std::string>> stages;
  for (const auto& r : runs) {
    const nlohmann::json& st = r["stages"];
    if (st.value("samples", 0) == 0) continue;
    for (const char* k : {"to_backend", "decode", "wait_set", "fusion", "send", "to_sensor"})
      stages.push_back({std::to_string(r["sensors"].get<int>()), k, v(st[k]["p50_ms"]), v(st[k]["p99_ms"]),
                        v(st["slowest_1pct"][k])});
  }
  if (!stages.empty()) print_table({"sensors", "stage", "p50 ms", "p99 ms", "slowest 1 % mean ms"}, stages);
}

const CommandRegistrar reg([](CLI::App& root) {
  auto a = std::make_shared<LatencyArgs>();
  CLI::App& bench = group(root, "bench", "Side-by-side benchmarks");
  CLI::App* cmd = bench.add_subcommand("latency", "Loop latency and bandwidth of N simulated sensors over ZeroMQ");
  cmd->add_option("--sensors", a->sensors, "Sensors (default: 4, 20 and 50)");
  cmd->add_option("--persons", a->persons, "People in the scene");
  cmd->add_option("--duration", a->duration, "Measured seconds per run");
  cmd->add_option("--warmup", a->warmup, "Seconds before measuring (connections, track birth)");
  cmd->add_option("--port", a->port, "Backend port on loopback (outputs on port + 1)")->check(CLI::Range(1, 65534));
  cmd->add_flag("--no-clouds", a->no_clouds, "Poses only (no semantic clouds, no map integration)");
  cmd->add_option(
         "--precompute", a->precompute,
         "Frames of sensor output prepared before the run and sent cyclically (0: render and run the sensors live)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--deferred-occlusion", a->deferred_occlusion, kDeferredOcclusionHelp);
  cmd->add_option("--realtime", a->realtime, kRealtimeHelp);
  cmd->add_option("--mcap", a->mcap, "Record each run as MCAP while measuring (what recording costs the loop)");
  cmd->add_option("--record", a->record,
                  "Record the messages the backend takes (edgescene replay F --rig sim:N: the backend's work on the "
                  "same input again, e.g. under callgrind to compare two builds' instruction counts)");
  cmd->add_flag("--json", a->json_out, "Print one JSON object on stdout");
  cmd->callback([a] { run(*a); });
});

}  // namespace
}  // namespace edgescene::apps
