// `edgescene backend --rig R [--prior-map M] [--listen tcp://*:5555] [--viewer-port 8080 [--bind ADDR] [--viewer-token
// T]] [--foxglove-port P] [--snapshot DIR [--snapshot-period 10]]
// [--stale-at-start 1] [--record FILE] [--mcap FILE] [--out FILE] [--poses-out FILE] [--duration S] [--curve-key FILE
// --authorised FILE…] [--json]`: the central backend process. Sensors connect to --listen; feedback, persons and map go
// out on the listen port + 1. Runs until SIGINT/SIGTERM or --duration; then prints its summary. With --snapshot DIR it
// resumes from DIR/map.esmap (unless --prior-map) and snapshots it periodically (docs/security.md).
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <thread>

#include "apps/command.hpp"
#include "io/poses3d_jsonl.hpp"
#include "runtime/realtime.hpp"
#include "runtime/live_backend.hpp"
#include "apps/output.hpp"
#include "runtime/run_results.hpp"
#include "backend/map/snapshot.hpp"

namespace edgescene::apps {
using namespace edgescene::runtime;
namespace {

struct BackendArgs {
  std::string rig, prior_map, listen = "tcp://*:5555", snapshot, record, mcap, out, poses_out, curve_key;
  std::string viewer_bind = "127.0.0.1", viewer_token;
  std::vector<std::string> authorised;
  int viewer_port = 8080;
  int foxglove_port = -1;
  double duration = 0;
  double stale_at_start = net::kStaleAtStartLimitS;
  double snapshot_period = 10;  ///< s; a kill -9 loses at most this much of the map (0: only at exit)
  bool snapshot_period_given = false;
  int realtime = 0;  // SCHED_FIFO priority, 0 = off
  bool deferred_occlusion = false;
  bool json_out = false;
};

// The map to start from. --prior-map wins over DIR/map.esmap (an operator who names a map means it);
// otherwise a restarted backend resumes from its own last snapshot. Either is said on stderr.
std::optional<map::VoxelMap> starting_map(const BackendArgs& a) {
  const std::filesystem::path resume =
      a.snapshot.empty() ? std::filesystem::path{} : std::filesystem::path(a.snapshot) / "map.esmap";
  const bool can_resume = !resume.empty() && std::filesystem::exists(resume);
  std::optional<map::VoxelMap> m;
  if (!a.prior_map.empty()) {
    m.emplace();
    map::load_snapshot(a.prior_map, &*m);
    if (can_resume)
      std::cerr << "backend: starting from --prior-map " << a.prior_map << ", not resuming from " << resume.string()
                << " (it will be overwritten)\n";
  } else if (can_resume) {
    m.emplace();
    try {
      map::load_snapshot(resume, &*m);
    } catch (const std::exception& e) {  // never overwrite a map the operator may still want
      throw std::runtime_error("backend: cannot resume: " + std::string(e.what()) +
                               " (move it away, or start from --prior-map)");
    }
    std::cerr << "backend: resuming from " << resume.string() << " (" << m->size() << " voxels)\n";
  }
  return m;
}

// Before anything binds: ZeroMQ and the viewer would otherwise take a 5-digit port modulo 65536.
void check_ports(const BackendArgs& a) {
  try {
    net::next_port(a.listen);  // the listen port and its + 1 (outputs)
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(std::string("backend: --listen: ") + e.what());
  }
  if (a.viewer_port < -1 || a.viewer_port > 65535)
    throw std::runtime_error("backend: --viewer-port " + std::to_string(a.viewer_port) +
                             ": must be 1..65535, 0 (any free port) or -1 (no viewer)");
  if (a.foxglove_port < -1 || a.foxglove_port > 65535)
    throw std::runtime_error("backend: --foxglove-port " + std::to_string(a.foxglove_port) +
                             ": must be 1..65535, 0 (any free port) or -1 (none)");
}

void run(const BackendArgs& a) {
  check_ports(a);
  apply_realtime_option(a.realtime, "backend");
  install_stop_signals();
  LiveBackendOptions o;
  o.service.listen = a.listen;
  o.service.stale_at_start_s = a.stale_at_start;
  o.node.pose.deferred_occlusion = a.deferred_occlusion;
  o.viewer_port = a.viewer_port;
  o.viewer_bind = a.viewer_bind;
  o.viewer_token = a.viewer_token;
  o.record = a.record;
  o.mcap = a.mcap;
  o.foxglove_port = a.foxglove_port;
  if (a.snapshot_period_given && a.snapshot.empty())
    throw std::runtime_error("backend: --snapshot-period needs --snapshot DIR");
  if (!a.snapshot.empty()) {
    std::filesystem::create_directories(a.snapshot);
    o.snapshot = (std::filesystem::path(a.snapshot) / "map.esmap").string();
    o.snapshot_period_s = a.snapshot_period;
  }
  if (!a.curve_key.empty()) {
    o.service.sockets.curve =
        net::CurveOptions{net::CurveOptions::Role::kServer, net::load_curve_keys(a.curve_key), ""};
    for (const auto& f : a.authorised)
      for (net::AuthorisedKey& k : net::read_authorised_file(f)) o.authorised_keys.push_back(std::move(k));
    if (o.authorised_keys.empty())
      throw std::runtime_error("backend: --curve-key needs at least one --authorised key file");
  }
  std::optional<map::VoxelMap> prior = starting_map(a);
  LiveBackend backend(load_rig_arg(a.rig), o, prior ? &*prior : nullptr);
  std::ofstream out;
  if (!a.out.empty()) {
    out.open(a.out);
    if (!out) throw std::runtime_error("backend: cannot write " + a.out);
  }
  std::optional<io::Poses3dWriter> poses_out;
  if (!a.poses_out.empty()) poses_out.emplace(a.poses_out);
  if (out.is_open() || poses_out)
    backend.on_result([&out, &poses_out](const pose3d::PoseFrameResult& r) {
      if (out.is_open()) out << result_line(r).dump() << '\n';
      if (poses_out) poses_out->write(r.stamp, r.fused.persons);
    });
  backend.start();
  std::cerr << "backend: sensors connect to " << a.listen << ", outputs on " << net::next_port(a.listen) << '\n';
  if (backend.viewer_port() >= 0) std::cerr << "backend: viewer at " << backend.viewer_url() << '\n';
  if (!backend.foxglove_url().empty()) std::cerr << "backend: Foxglove at " << backend.foxglove_url() << '\n';
  const auto t0 = std::chrono::steady_clock::now();
  auto save = [&] {
    if (a.snapshot.empty()) return;
    std::filesystem::create_directories(a.snapshot);
    // The map belongs to the backend thread: the final snapshot is taken once it has stopped (at exit).
    map::save_snapshot(backend.node().map(), std::filesystem::path(a.snapshot) / "map.esmap");
  };
  while (!stop_requested()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (a.duration > 0 && t >= a.duration) break;
    const viewer::Status s = backend.status();
    int connected = 0;
    for (const auto& x : s.sensors) connected += x.connected;
    progress("backend: " + std::to_string(connected) + " sensors, " + fmt(s.fused_hz, 1) + " sets/s, s",
             static_cast<long>(t), static_cast<long>(a.duration));
  }
  backend.stop();
  save();
  nlohmann::json j = backend.summary();
  if (!a.snapshot.empty()) {
    j["snapshot"] = (std::filesystem::path(a.snapshot) / "map.esmap").string();
    j["snapshot_period_s"] = a.snapshot_period;
  }
  if (a.json_out) {
    print_json(j);
  } else {
    std::cout << j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << '\n';
  }
}

const CommandRegistrar keygen_reg([](CLI::App& root) {
  auto file = std::make_shared<std::string>();
  auto json_out = std::make_shared<bool>(false);
  CLI::App* cmd = root.add_subcommand("keygen", "Write a new CURVE key pair (public line, secret line) to a file");
  cmd->add_option("file", *file, "Key file to write")->required();
  cmd->add_flag("--json", *json_out, "Print one JSON object on stdout");
  cmd->callback([file, json_out] {
    const net::CurveKeys k = net::make_curve_keys();
    net::save_curve_keys(k, *file);
    if (*json_out)
      print_json({{"file", *file}, {"public_key", k.public_key}});
    else
      std::cout << k.public_key << '\n';
  });
});

const CommandRegistrar reg([](CLI::App& root) {
  auto a = std::make_shared<BackendArgs>();
  CLI::App* cmd = root.add_subcommand("backend", "Run the central backend (ZeroMQ in, feedback out, viewer)");
  cmd->add_option("--rig", a->rig, "Rig file, or sim[:C] for the simulated hall with 20 (or C) cameras")->required();
  cmd->add_option("--prior-map", a->prior_map,
                  "Prior map snapshot (backend/map/snapshot) to start from; wins over resuming from --snapshot DIR");
  cmd->add_option("--listen", a->listen, "Endpoint the sensors connect to (outputs on its port + 1)");
  cmd->add_option("--viewer-port", a->viewer_port,
                  "HTTP + WebSocket port of the viewer (0: any free port, -1: no viewer)");
  cmd->add_option("--bind,--viewer-bind", a->viewer_bind, kViewerBindHelp);
  cmd->add_option("--viewer-token", a->viewer_token, kViewerTokenHelp)->envname("EDGESCENE_VIEWER_TOKEN");
  cmd->add_option("--foxglove-port", a->foxglove_port, kFoxglovePortHelp);
  cmd->add_option("--snapshot", a->snapshot,
                  "Folder of the map snapshot (map.esmap): written every --snapshot-period s and at exit; a restarted "
                  "backend resumes from it");
  auto* period = cmd->add_option("--snapshot-period", a->snapshot_period,
                                 "Seconds between snapshots (default 10; 0: only at exit)")
                     ->check(CLI::NonNegativeNumber);
  cmd->add_option("--stale-at-start", a->stale_at_start,
                  "Drop frames stamped more than S s before the backend started (the backlog sensors queued while it "
                  "was down; counted as stale_at_start). 0: keep them (needed for replay --to)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--record", a->record, "Record every incoming message to this file (edgescene replay)");
  cmd->add_option("--mcap", a->mcap,
                  "Record the outputs and sensor messages as MCAP (ROS 2 messages; docs/interop.md)");
  cmd->add_option("--out", a->out, "Write the fused 3D persons, one JSON line per frame set");
  cmd->add_option("--poses-out", a->poses_out,
                  "Write the fused 3D persons as poses3d JSON lines (io/poses3d_jsonl.hpp: frame, stamp_ns, persons "
                  "with id and 19 joints, metres)");
  cmd->add_flag("--deferred-occlusion", a->deferred_occlusion, kDeferredOcclusionHelp);
  cmd->add_option("--realtime", a->realtime, kRealtimeHelp);
  cmd->add_option("--duration", a->duration, "Seconds to run (0: until SIGINT/SIGTERM)");
  cmd->add_option("--curve-key", a->curve_key, "Server CURVE key file (turns CURVE on)");
  cmd->add_option("--authorised", a->authorised,
                  "Sensors allowed in: a key file from keygen (any camera id), or lines 'PUBLIC_KEY [id1,id2,...]' "
                  "(a bare key: any camera id; with ids: only those, others rejected and counted)");
  cmd->add_flag("--json", a->json_out, "Print one JSON object on stdout");
  cmd->callback([a, period] {
    a->snapshot_period_given = period->count() > 0;
    run(*a);
  });
});

}  // namespace
}  // namespace edgescene::apps
