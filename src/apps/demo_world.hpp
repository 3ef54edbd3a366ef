#pragma once
// The demo's simulated world (until the sim layer's 20-sensor hall lands): a ring of ceiling cameras
// around a walking area with people (sim/pose_scene), every other camera RGB-D, and for each RGB-D
// camera the semantic cloud it would send of a furnished room built around the ring (sim/room_depth).
// Shared by `demo`, `bench latency` and `sensor --input sim`, so that separate processes simulate the
// same scene: frame k is a pure function of (cameras, persons, seed, k), and k comes from the wall clock.
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "core/rig.hpp"
#include "core/semantic_cloud.hpp"
#include "sim/pose_scene.hpp"

namespace edgescene::apps {

struct DemoWorldOptions {
  int cameras = 20;         ///< issue 6: the 20-sensor simulated hall
  int persons = 8;          ///< issue 6: with 8 people
  std::uint64_t seed = 1;
  double rate = 30;         ///< Hz; DESIGN: 2.5D poses at 30 Hz
  bool clouds = true;       ///< render the RGB-D cameras' semantic clouds (≈ 0.1 s per camera, once)
};

struct DemoWorld {
  DemoWorldOptions options;
  Rig rig;
  std::unique_ptr<sim::PoseScene> scene;
  std::vector<std::optional<SemanticCloud>> clouds;  ///< per rig camera (RGB-D only), sensor frame
};

DemoWorld make_demo_world(const DemoWorldOptions& options);

/// The scene frame of the current instant: frames are counted from the last UTC midnight on the
/// system clock (the sensors' NTP-synchronised clock), so processes started apart agree on frame k.
int current_frame(const DemoWorld& world);
/// System-clock time (ns since the epoch) at which frame k is due.
std::int64_t frame_due_ns(const DemoWorld& world, int k);

}  // namespace edgescene::apps
