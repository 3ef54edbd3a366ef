#pragma once
// The demo's simulated world: the sim layer's hall (sim/hall_scene default_hall, sim/hall_rig, people
// walking, sitting and standing) stepped by its virtual sensor network (sim/virtual_network) into the
// per-camera network outputs (HeatmapFrame) that each simulated sensor's real SensorNode processes.
// Shared by `demo`, `bench latency` and `sensor --input sim`, so that separate processes simulate the
// same scene: frame k is a function of (cameras, persons, seed, k) only, k counts frames of the wall
// clock since the last UTC midnight, and the people's scripts loop every `DemoWorldOptions::script_s`.
#include <cstdint>
#include <memory>
#include <string>

#include "core/person.hpp"
#include "core/rig.hpp"
#include "sim/virtual_network.hpp"

namespace edgescene::runtime {

struct DemoWorldOptions {
  int cameras = 20;  ///< paper §V: the 20-sensor hall
  int rgbd = -1;     ///< RGB-D (+ thermal) sensors; −1: one in five (paper §4: 4 of 20), at least 1
  int persons = 8;   ///< paper §V: with 8 people
  std::uint64_t seed = 1;
  double rate = 30;    ///< Hz; DESIGN: 2.5D poses at 30 Hz
  bool clouds = true;  ///< segmentation + semantic clouds at ~1 Hz (RGB-D sensors)
  /// s the people's scripts cover before the scene repeats (people jump back to their starts then).
  /// An hour: planning it takes ≈ 0.3 s at start-up (120 s took 15 ms but made everyone jump every 2 min).
  double script_s = 3600;
};

struct DemoWorld {
  DemoWorldOptions options;
  Rig rig;
  std::unique_ptr<sim::VirtualSensorNetwork> network;
  Stamp epoch = 0;       ///< system-clock ns of frame 0 (last UTC midnight)
  int cycle_frames = 1;  ///< the people's scripts repeat after this many frames
};

DemoWorld make_demo_world(const DemoWorldOptions& options);
/// The hall rig only (cheap; `--rig sim[:C]` of backend/replay must equal the sensors' rig).
Rig make_demo_rig(const DemoWorldOptions& options);
/// `sim` → 20 cameras, `sim:C` → C cameras; throws on anything else.
DemoWorldOptions demo_world_options(const std::string& rig_arg);
/// sim:N's bound. make_hall_rig's RGB-D mount choice is cubic in N (N/5 RGB-D cameras, each checked
/// against every mount and every earlier choice): sim:100000 spun for good; `backend --rig sim:1000`
/// starts in 2 s with 240 MB (measured, /usr/bin/time, on two shared cores).
inline constexpr int kMaxSimCameras = 1000;
inline constexpr const char* kMaxSimCamerasWhy =
    "50 times the paper's 20-camera hall; building the simulated hall's rig grows with N cubed";

/// The frame of the current instant on the system clock (the sensors' NTP-synchronised clock).
int current_frame(const DemoWorld& world);
/// System-clock time (ns since the epoch) at which frame k is due.
std::int64_t frame_due_ns(const DemoWorld& world, int k);
/// Renders wall frame k (scene frame k mod cycle); every view's stamp is moved onto the wall clock
/// (frame_due_ns(k) + the simulated trigger jitter). Not thread-safe (one network per thread).
sim::SimFrame render_frame(DemoWorld& world, int k);
/// The people's true poses at a wall-clock stamp (thread-safe: pure function of the scripts).
Persons3D truth_at(const DemoWorld& world, Stamp stamp);

}  // namespace edgescene::runtime
