// `edgescene sensor --input sim --id ID [--id ID…] --backend tcp://HOST:PORT [--rig sim[:C]] [--persons P]
// [--seed S] [--duration S] [--curve-key FILE --server-key FILE] [--json]`: simulated smart edge sensors
// of the shared scene (apps/demo_world), talking to a backend over ZeroMQ (apps/networked_sensor).
// Real inputs (images, the CNNs) are the sensor issue's; they reuse run_sim_sensors' network loop shape.
#include <iostream>

#include "apps/command.hpp"
#include "apps/live_backend.hpp"
#include "apps/networked_sensor.hpp"
#include "apps/output.hpp"

namespace edgescene::apps {
namespace {

struct SensorArgs {
  std::string input = "sim", backend = "tcp://127.0.0.1:5555", rig = "sim", curve_key, server_key;
  std::vector<std::string> ids;
  int persons = 8;
  std::uint64_t seed = 1;
  double duration = 0;
  bool json_out = false;
};

void run(const SensorArgs& a) {
  if (a.input != "sim") throw std::runtime_error("sensor: only --input sim is built into this command so far");
  install_stop_signals();
  DemoWorldOptions wo;
  if (a.rig != "sim") {
    if (a.rig.rfind("sim:", 0) != 0) throw std::runtime_error("sensor: --input sim needs --rig sim or sim:C");
    wo.cameras = std::stoi(a.rig.substr(4));
  }
  wo.persons = a.persons;
  wo.seed = a.seed;
  const DemoWorld world = make_demo_world(wo);
  SimSensorRunOptions o;
  for (const auto& id : a.ids) {
    const int i = world.rig.index_of(id);
    if (i < 0) throw std::runtime_error("sensor: no camera " + id + " in the simulated rig");
    o.cameras.push_back(i);
  }
  o.duration_s = a.duration;
  o.stop = &stop_requested();
  o.link.backend = a.backend;
  if (!a.curve_key.empty()) {
    if (a.server_key.empty()) throw std::runtime_error("sensor: --curve-key needs --server-key");
    o.link.sockets.curve =
        net::CurveOptions{net::CurveOptions::Role::kClient, net::load_curve_keys(a.curve_key), net::load_curve_keys(a.server_key).public_key};
  }
  std::cerr << "sensor: " << (o.cameras.empty() ? world.rig.size() : o.cameras.size()) << " simulated sensor(s) → "
            << a.backend << '\n';
  const SimSensorReport r = run_sim_sensors(world, o);
  nlohmann::json sensors = nlohmann::json::array();
  for (const auto& s : r.sensors)
    sensors.push_back({{"id", s.id}, {"poses_sent", s.stats.poses_sent}, {"clouds_sent", s.stats.clouds_sent},
                       {"dropped", s.stats.dropped}, {"feedback", s.stats.feedback},
                       {"kBps", static_cast<double>(s.stats.pose_bytes + s.stats.cloud_bytes) / 1e3 / std::max(1e-9, r.total_s)}});
  const nlohmann::json j{{"sensors", sensors}, {"run_s", r.total_s}, {"late_frames", r.late_ticks}};
  if (a.json_out) print_json(j);
  else std::cout << j.dump(2) << '\n';
}

const CommandRegistrar reg([](CLI::App& root) {
  auto a = std::make_shared<SensorArgs>();
  CLI::App* cmd = root.add_subcommand("sensor", "Run smart edge sensor(s) connected to a backend");
  cmd->add_option("--input", a->input, "sim: simulated sensors of the shared scene");
  cmd->add_option("--id", a->ids, "Camera id(s) to run (default: all of the rig)");
  cmd->add_option("--backend", a->backend, "The backend's listen endpoint tcp://HOST:PORT");
  cmd->add_option("--rig", a->rig, "sim or sim:C (the simulated ring of C cameras)");
  cmd->add_option("--persons", a->persons, "People in the simulated scene");
  cmd->add_option("--seed", a->seed, "Scene seed (the backend's and all sensors' must agree)");
  cmd->add_option("--duration", a->duration, "Seconds to run (0: until SIGINT/SIGTERM)");
  cmd->add_option("--curve-key", a->curve_key, "This sensor's CURVE key file");
  cmd->add_option("--server-key", a->server_key, "The backend's public key file");
  cmd->add_flag("--json", a->json_out, "Print one JSON object on stdout");
  cmd->callback([a] { run(*a); });
});

}  // namespace
}  // namespace edgescene::apps
