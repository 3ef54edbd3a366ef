#pragma once
// Stage 5: the ground plane in the sensor frame, from the extrinsics (world z = 0 is the floor,
// original.md §3.9 step 4) or, for a sensor without extrinsics, by RANSAC on the filtered cloud.
#include <Eigen/Geometry>
#include <optional>
#include <span>

namespace edgescene::sensor::cloud {

/// Points p with n·p + d = 0; n·p + d is the height above the plane (n points up, away from the floor).
struct Plane {
  Eigen::Vector3f n = Eigen::Vector3f::UnitZ();
  float d = 0;
  float height(const Eigen::Vector3f& p) const { return n.dot(p) + d; }
};

/// The world plane z = floor_z expressed in the camera frame of T_world_camera.
Plane ground_from_extrinsics(const Eigen::Isometry3d& T_world_camera, double floor_z = 0);

struct RansacGroundOptions {
  int iterations = 200;         ///< measured: the floor of an indoor view is found well within 200 draws
  double inlier_distance = 0.03;///< m; about the D455's depth noise at 3 m
  double max_tilt_deg = 60;     ///< the floor normal lies within 60° of the image's up (−y); cameras held upright
  unsigned seed = 1;            ///< fixed: the node is deterministic
};

/// The largest plane whose normal is within max_tilt_deg of the camera's up direction (−y) and that
/// lies below the camera; nullopt when fewer than 3 points or no such plane.
std::optional<Plane> ransac_ground(std::span<const Eigen::Vector3f> points, const RansacGroundOptions& options = {});

}  // namespace edgescene::sensor::cloud
