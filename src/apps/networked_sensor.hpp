#pragma once
// The networked sensor loop for simulated sensors (`edgescene sensor --input sim`, `demo`, `bench
// latency`): at every frame of the shared clock each simulated sensor publishes its 2.5D pose list
// (with its last measured feedback delay), RGB-D sensors their semantic cloud once per cloud period,
// and in between every sensor collects its feedback and measures the loop latency. One thread drives
// all the sensors it is given (each with its own sockets), so 50 sensors do not need 50 threads.
#include <atomic>
#include <string>
#include <vector>

#include "apps/demo_world.hpp"
#include "net/sensor_link.hpp"

namespace edgescene::apps {

struct SimSensorRunOptions {
  std::vector<int> cameras;    ///< rig indices to simulate; empty = all
  double duration_s = 10;      ///< ≤ 0: until stop
  double warmup_s = 0;         ///< latencies measured before this are discarded (connection set-up, track birth)
  double cloud_period_s = 1;   ///< DESIGN: semantic cloud at ~1 Hz
  net::SensorLinkOptions link;
  const std::atomic<bool>* stop = nullptr;
};

struct SimSensorReport {
  struct Sensor {
    std::string id;
    bool rgbd = false;
    net::SensorLinkStats stats;
    long bad_feedback = 0, lost_feedback = 0;
    std::vector<double> round_trips_ms;
  };
  std::vector<Sensor> sensors;
  double elapsed_s = 0;    ///< measured part (after warm-up)
  double total_s = 0;      ///< whole run (the byte counters cover it)
  long late_ticks = 0;     ///< frames published more than one period late (the machine could not keep up)
};

SimSensorReport run_sim_sensors(const DemoWorld& world, const SimSensorRunOptions& options);

}  // namespace edgescene::apps
