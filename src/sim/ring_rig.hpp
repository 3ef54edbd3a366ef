#pragma once
// Synthetic camera rigs: wall-mounted cameras just below the ceiling around a room, all looking down
// at its centre, as in the paper's lab (20 smart edge sensors around a room, docs/reference/original-system.md §1).
#include <cstdint>

#include "core/look_at.hpp"
#include "core/rig.hpp"
#include "sim/scene_area.hpp"

namespace edgescene::sim {

struct RingRigOptions {
  Eigen::Vector2i image_size{1280, 720};  ///< RealSense D455 colour stream at 720p (the paper's RGB-D sensor)
  double focal_px = 640;                  ///< D455 colour HFOV ≈ 90° → fx = 640 px at 1280 px width
  Distortion distortion{-0.04, 0.012, 0.0004, -0.0003, 0};  ///< mild barrel lens, typical of D455 factory calibration
  double distortion_spread = 0.25;  ///< relative per-camera variation of the coefficients (no two lenses alike)
  double height_min = 2.5, height_max = 3.0;  ///< mounting heights just below a 3 m ceiling (task brief)
  double area_side_at_20 = 8.0;               ///< m; floor side for 20 cameras (the paper's 20-sensor room is ~8×8 m)
  double area_side_min = 6.0, area_side_max = 10.0;  ///< side = 8·√(C/20) clamped: room grows with the rig
  double wall_margin = 0.6;            ///< m between the walking area's edge and the walls carrying the cameras
  double aim_height = 1.0;             ///< m; cameras look at the room centre at torso height
  double aim_jitter = 0.3;             ///< m; random offset of each camera's look-at point (hand-mounted, not exact)
  CameraKind kind = CameraKind::kRgb;  ///< kRgbd makes the detection model fill keypoint depth
  std::uint64_t seed = 7;              ///< deterministic jitter of heights, aim points and lenses
};

/// The walking area the ring for `cameras` cameras surrounds (centred at the origin, floor z = 0).
SceneArea ceiling_ring_area(int cameras, const RingRigOptions& options = {});

/// `cameras` cameras evenly spaced along the walls of a square room around ceiling_ring_area(), at
/// heights alternating between height_min and height_max, each aimed at the centre. Deterministic in
/// (cameras, options). Ids are "cam_00", "cam_01", ….
Rig make_ceiling_ring_rig(int cameras, const RingRigOptions& options = {});

/// The rig with every camera pose re-expressed in a new world frame: T_new_world_camera =
/// T_new_old · T_old_world_camera (e.g. to turn a y-down calibration into our z-up world).
Rig transform_rig(const Rig& rig, const Eigen::Isometry3d& T_new_old);

/// `count` cameras of `rig` picked evenly by index (all when count ≥ size), keeping rig order.
Rig select_cameras(const Rig& rig, int count);

}  // namespace edgescene::sim
