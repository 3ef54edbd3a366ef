#pragma once
// The paper's camera network for a hall: cameras just below the ceiling along the four walls, each
// tilted down toward the hall's centre; some RGB-D (with a thermal camera), the rest RGB-only
// (paper §4: 20 sensors, of which 4 are the new RGB-D + thermal nodes).
#include <cstdint>

#include "core/rig.hpp"
#include "core/rig_io.hpp"
#include "sim/hall_scene.hpp"

namespace edgescene::sim {

struct HallRigOptions {
  int cameras = 20;  ///< paper §4: 20 smart edge sensors
  int rgbd = 4;      ///< paper §4: 4 Jetson NX nodes with D455 (+ thermal); the rest RGB
  Eigen::Vector2i image_size{848,
                             480};  ///< D455 colour at 848×480 (docs/reference/original-system.md §3.8 code comments)
  double focal_px = 424;            ///< D455 colour HFOV ≈ 90° at 848 px
  Distortion distortion{-0.04, 0.012, 0.0004, -0.0003, 0};  ///< mild barrel lens (as sim/ring_rig.hpp)
  double mount_below_ceiling = 0.4;                         ///< m; ceiling mounts
  double wall_inset = 0.2;                                  ///< m from the wall
  double aim_fraction = 0.55;              ///< looks at the point this far from the camera's foot to the centre
  double aim_height = 0.5;                 ///< m
  Eigen::Vector2i thermal_size{160, 120};  ///< FLIR Lepton 3.5 (paper §3.1)
  double thermal_focal_px = 147;           ///< Lepton HFOV 57° at 160 px
  double thermal_offset_x = 0.03;          ///< m beside the colour camera
  std::uint64_t seed = 11;                 ///< per-camera calibration jitter
};

/// Cameras spread along the perimeter in proportion to wall length; the RGB-D ones are spread over
/// the long walls' middle. Ids "cam_00" … . `extras` receives depth and thermal blocks.
Rig make_hall_rig(const HallScene& scene, const HallRigOptions& options = {}, RigExtras* extras = nullptr);

}  // namespace edgescene::sim
