#pragma once
// `edgescene sensor --input sim …`: simulated smart edge sensors of the shared scene (apps/demo_world)
// talking to a backend over ZeroMQ (apps/networked_sensor). cmd_sensor.cpp dispatches here.
#include <cstdint>
#include <string>
#include <vector>

namespace edgescene::apps {

struct SimSensorArgs {
  std::string backend = "tcp://127.0.0.1:5555", rig = "sim", curve_key, server_key, ready_file;
  std::vector<std::string> ids;
  int persons = 8;
  std::uint64_t seed = 1;
  double duration = 0;
  bool json_out = false;
};

void run_sim_sensor_command(const SimSensorArgs& args);

}  // namespace edgescene::apps
