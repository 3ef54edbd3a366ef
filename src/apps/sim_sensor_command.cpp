// `edgescene sensor --input sim --id ID [--id ID…] --backend tcp://HOST:PORT [--rig sim[:C]] [--persons P]
// [--seed S] [--duration S] [--curve-key FILE --server-key FILE] [--json]`: simulated smart edge sensors
// of the shared scene (runtime/demo_world), talking to a backend over ZeroMQ (runtime/networked_sensor).
// Real inputs (runtime/input_sensor) run the same networked sensor step (runtime/networked_sensor_loop).
#include "apps/sim_sensor_command.hpp"

#include <iostream>

#include "runtime/live_backend.hpp"
#include "runtime/networked_sensor.hpp"
#include "apps/output.hpp"

namespace edgescene::apps {
using namespace edgescene::runtime;

void run_sim_sensor_command(const SimSensorArgs& a) {
  install_stop_signals();
  DemoWorldOptions wo = demo_world_options(a.rig);
  wo.persons = a.persons;
  wo.seed = a.seed;
  DemoWorld world = make_demo_world(wo);
  SimSensorRunOptions o;
  for (const auto& id : a.ids) {
    const int i = world.rig.index_of(id);
    if (i < 0) throw std::runtime_error("sensor: no camera " + id + " in the simulated rig");
    o.cameras.push_back(i);
  }
  o.duration_s = a.duration;
  o.ready_file = a.ready_file;
  o.stop = &stop_requested();
  o.link.backend = a.backend;
  if (!a.curve_key.empty()) {
    if (a.server_key.empty()) throw std::runtime_error("sensor: --curve-key needs --server-key");
    o.link.sockets.curve = net::CurveOptions{net::CurveOptions::Role::kClient, net::load_curve_keys(a.curve_key),
                                             net::load_curve_keys(a.server_key).public_key};
  }
  std::cerr << "sensor: " << (o.cameras.empty() ? world.rig.size() : o.cameras.size()) << " simulated sensor(s) → "
            << a.backend << '\n';
  const SimSensorReport r = run_sim_sensors(world, o);
  nlohmann::json sensors = nlohmann::json::array();
  for (const auto& s : r.sensors)
    sensors.push_back(
        {{"id", s.id},
         {"poses_sent", s.stats.poses_sent},
         {"clouds_sent", s.stats.clouds_sent},
         {"dropped", s.stats.dropped},
         {"feedback", s.stats.feedback},
         {"kBps", static_cast<double>(s.stats.pose_bytes + s.stats.cloud_bytes) / 1e3 / std::max(1e-9, r.total_s)}});
  const nlohmann::json j{{"sensors", sensors}, {"run_s", r.total_s},           {"late_frames", r.late_ticks},
                         {"frames", r.frames}, {"sim_ms_per_frame", r.sim_ms}, {"sensor_ms_per_frame", r.sensor_ms}};
  if (a.json_out)
    print_json(j);
  else
    std::cout << j.dump(2) << '\n';
}

}  // namespace edgescene::apps
