#pragma once
// The networked sensor loop for simulated sensors (`edgescene sensor --input sim`, `demo`, `bench
// latency`): at every frame of the shared clock the hall's virtual sensor network renders every
// camera's network outputs (HeatmapFrame), each simulated sensor runs them through its real
// sensor::SensorNode and publishes the node's 2.5D pose list every frame and its semantic cloud when
// one was due (RGB-D, ~1 Hz), and in between collects its feedback (SensorNode::apply) and measures
// the loop latency. One thread drives all the sensors it is given (each with its own sockets); each
// runs the same step as a real sensor (runtime/networked_sensor_loop.hpp).
#include <atomic>
#include <string>
#include <vector>

#include "runtime/demo_world.hpp"
#include "runtime/networked_sensor_loop.hpp"
#include "net/sensor_link.hpp"
#include "sensor/sensor_node_options.hpp"

namespace edgescene::runtime {

struct SimSensorRunOptions {
  std::vector<int> cameras;  ///< rig indices to simulate; empty = all
  double duration_s = 10;    ///< ≤ 0: until stop
  double warmup_s = 0;       ///< latencies measured before this are discarded (connection set-up, track birth)
  net::SensorLinkOptions link;
  sensor::SensorNodeOptions sensor;  ///< every simulated sensor's node (defaults: sensor_node_options.hpp)
  /// > 0: render and process this many frames before the run and publish their outputs cyclically (stamps
  /// moved to the current frame). `bench latency` uses it to measure the loop without the simulation's
  /// rendering and the sensors' own compute in the way (the loop latency is measured without CNN time).
  int precompute_frames = 0;
  /// Non-empty: this file is created once every sensor has published its first pose list (readiness for
  /// orchestration and tests: "the sensor is live").
  std::string ready_file;
  const std::atomic<bool>* stop = nullptr;
};

struct SimSensorReport {
  using Sensor = NetworkedSensorReport;
  std::vector<Sensor> sensors;
  double elapsed_s = 0;              ///< measured part (after warm-up)
  double total_s = 0;                ///< whole run (the byte counters cover it)
  long late_ticks = 0;               ///< frames skipped because the previous one was not done in time (CPU-bound)
  long frames = 0;                   ///< frames rendered and published (all sensors each)
  double sim_ms = 0, sensor_ms = 0;  ///< mean per frame: rendering all cameras; SensorNode::process, given sensors
};

SimSensorReport run_sim_sensors(DemoWorld& world, const SimSensorRunOptions& options);

}  // namespace edgescene::runtime
