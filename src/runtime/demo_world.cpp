#include "runtime/demo_world.hpp"

#include <charconv>
#include <cmath>
#include <stdexcept>

#include "core/system_clock.hpp"

namespace edgescene::runtime {

namespace {

constexpr std::int64_t kDayNs = 86'400'000'000'000;

sim::HallRigOptions rig_options(const DemoWorldOptions& o) {
  if (o.cameras < 1) throw std::invalid_argument("demo world: need at least one camera");
  sim::HallRigOptions r;
  r.cameras = o.cameras;
  r.rgbd = o.rgbd >= 0 ? std::min(o.rgbd, o.cameras) : std::max(1, o.cameras / 5);
  return r;
}

}  // namespace

DemoWorldOptions demo_world_options(const std::string& arg) {
  DemoWorldOptions o;
  if (arg == "sim") return o;
  if (arg.rfind("sim:", 0) != 0) throw std::runtime_error("rig '" + arg + "': expected sim or sim:N");
  const std::string n = arg.substr(4);
  int cameras = 0;
  const auto [end, ec] = std::from_chars(n.data(), n.data() + n.size(), cameras);
  if (n.empty() || ec == std::errc::invalid_argument || end != n.data() + n.size())
    throw std::runtime_error("rig '" + arg + "': N must be an integer (sim:N, N cameras)");
  if (ec == std::errc::result_out_of_range || cameras < 1 || cameras > kMaxSimCameras)
    throw std::runtime_error("rig '" + arg + "': N must be 1.." + std::to_string(kMaxSimCameras) + " (" +
                             kMaxSimCamerasWhy + ")");
  o.cameras = cameras;
  return o;
}

Rig make_demo_rig(const DemoWorldOptions& o) { return sim::make_hall_rig(sim::default_hall(), rig_options(o)); }

DemoWorld make_demo_world(const DemoWorldOptions& o) {
  DemoWorld w;
  w.options = o;
  sim::VirtualNetworkOptions n;
  n.seed = o.seed;
  n.frame_rate = o.rate;
  n.thermal = false;  // nothing downstream of the SensorNode uses the thermal images yet
  n.people.persons = o.persons;
  n.people.seed = o.seed;
  n.people.duration_s = o.script_s;
  if (!o.clouds) n.cloud_period_s = 1e6;  // not due again within a run (and never sent: run_sim_sensors)
  w.network = std::make_unique<sim::VirtualSensorNetwork>(sim::make_default_network(n, rig_options(o)));
  w.rig = w.network->rig();
  w.epoch = system_clock_ns() / kDayNs * kDayNs;
  w.cycle_frames = std::max(1, static_cast<int>(std::floor(n.people.duration_s * o.rate)));
  return w;
}

int current_frame(const DemoWorld& w) {
  return static_cast<int>(std::floor(to_seconds(system_clock_ns() - w.epoch) * w.options.rate));
}

std::int64_t frame_due_ns(const DemoWorld& w, int k) { return w.epoch + from_seconds(k / w.options.rate); }

sim::SimFrame render_frame(DemoWorld& w, int k) {
  w.network->seek(k % w.cycle_frames);
  sim::SimFrame f = w.network->step();
  const Stamp shift = frame_due_ns(w, k) - f.stamp;
  f.index = k;
  f.stamp += shift;
  f.truth.stamp += shift;
  for (auto& v : f.views) v.frame.stamp += shift;
  return f;
}

Persons3D truth_at(const DemoWorld& w, Stamp stamp) {
  const double wall_s = to_seconds(stamp - w.epoch);
  const double cycle_s = w.cycle_frames / w.options.rate;
  const double t = wall_s - std::floor(wall_s / cycle_s) * cycle_s;
  Persons3D p;
  p.stamp = stamp;
  const sim::People& people = w.network->people();
  for (int i = 0; i < people.size(); ++i) p.persons.push_back(people.pose(i, t));
  return p;
}

}  // namespace edgescene::runtime
