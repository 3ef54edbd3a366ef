#pragma once
// The virtual sensor network: a hall, its people and its cameras, stepped frame by frame into
// exactly what the real sensors' networks output (sensor::HeatmapFrame per camera: person crops with
// joint heatmaps every frame; aligned depth for RGB-D sensors every frame; segmentation logits and
// object detections when a semantic cloud is due, ~1 Hz; thermal images at 9 Hz) plus the ground
// truth. Feed the frames to sensor::SensorNode::process(HeatmapFrame) — the in-process closed loop
// (sim/closed_loop.hpp) does that, and so can a demo or a networked simulator.
//
//   auto net = sim::make_default_network();          // the paper's hall: 20 cameras, 8 persons
//   for (int k = 0; k < 300; ++k) {
//     const sim::SimFrame f = net.step();            // frame k, all cameras (rig order)
//     for (const auto& v : f.views) node[v.camera].process(v.frame);
//   }
//
// Deterministic: frame k depends only on (scene, rig, options, k); step() must be called in order
// (it caches the static renders between moves of objects).
#include <memory>
#include <vector>

#include "core/person.hpp"
#include "core/rig.hpp"
#include "core/rig_io.hpp"
#include "sensor/sensor_frame.hpp"
#include "sim/camera_render.hpp"
#include "sim/hall_rig.hpp"
#include "sim/hall_scene.hpp"
#include "sim/people.hpp"
#include "sim/perception_model.hpp"

namespace edgescene::sim {

struct VirtualNetworkOptions {
  std::uint64_t seed = 1;
  double frame_rate = 30;                 ///< paper: 2.5D poses at 30 Hz
  Stamp start_stamp = 1'000'000'000'000;  ///< ns; an arbitrary non-zero epoch (1000 s)
  double cloud_period_s = 1.0;   ///< segmentation + semantic cloud ~1 Hz (docs/reference/original-system.md §3.8)
  double thermal_rate = 9;       ///< Hz; FLIR Lepton (paper §3.1)
  bool thermal = true;           ///< render thermal images (the in-process loop does not use them)
  double stamp_jitter_ms = 2.0;  ///< σ of a view's stamp about the frame time (trigger, NTP; assumed)
  double min_joint_depth = 0.1;  ///< m; joints closer to the camera plane are not imaged
  int depth_downsample = 2;      ///< aligned depth at colour / 2 = 424×240, a D455 depth mode; the
                                 ///< SensorNode scales keypoints into it (4× less ray casting)
  PeopleOptions people;
  PerceptionOptions perception;
  DepthNoiseOptions depth_noise;
  ThermalOptions thermal_model;
};

struct SimView {
  sensor::HeatmapFrame frame;       ///< the sensor's network outputs (the SensorNode's input)
  std::vector<int> crop_labels;     ///< true person per crop in frame.persons, −1 = false positive
  std::vector<PersonInView> truth;  ///< every person's projection and per-joint visibility here
  ImageU8 thermal;                  ///< when a thermal image is due (RGB-D sensors), else empty
};

struct SimFrame {
  int index = 0;
  Stamp stamp = 0;             ///< nominal frame time (each view's stamp jitters about it)
  double time_s = 0;           ///< since the start
  std::vector<SimView> views;  ///< rig order
  Persons3D truth;             ///< at `stamp`; ids 0..P−1, all joints valid
};

class VirtualSensorNetwork {
 public:
  VirtualSensorNetwork(HallScene scene, Rig rig, RigExtras extras, const VirtualNetworkOptions& options = {});
  ~VirtualSensorNetwork();
  VirtualSensorNetwork(VirtualSensorNetwork&&) noexcept;
  VirtualSensorNetwork& operator=(VirtualSensorNetwork&&) noexcept;

  /// Renders frame next_index() for every camera and advances.
  SimFrame step();
  /// Makes frame k the next one step() renders (a live simulator follows the wall clock and skips the
  /// frames it had no time for, or loops the scripts). The frames after a seek equal a sequential run's
  /// except for the RGB-D depth-noise pattern, which is redrawn at the next cloud.
  void seek(int k);
  int next_index() const;
  Stamp stamp_of(int k) const;
  /// True when frame k carries segmentation for camera c (a semantic cloud is due).
  bool cloud_due(int camera, int k) const;

  const HallScene& scene() const;
  const Rig& rig() const;
  const RigExtras& extras() const;
  const People& people() const;
  const VirtualNetworkOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The paper's setting: default_hall(), make_hall_rig() (20 cameras, 4 RGB-D + thermal), 8 persons.
VirtualSensorNetwork make_default_network(const VirtualNetworkOptions& options = {}, const HallRigOptions& rig = {});

}  // namespace edgescene::sim
