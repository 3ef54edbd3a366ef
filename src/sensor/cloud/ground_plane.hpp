#pragma once
// Stage 5: the ground plane in the sensor frame, from the extrinsics (world z = 0 is the floor,
// docs/reference/original-system.md §3.9 step 4) or, for a sensor without extrinsics, by RANSAC on the filtered cloud.
#include <Eigen/Geometry>
#include <optional>
#include <span>

#include "core/image.hpp"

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
  int iterations = 200;           ///< measured: the floor of an indoor view is found well within 200 draws
  double inlier_distance = 0.03;  ///< m; about the D455's depth noise at 3 m
  double max_tilt_deg = 60;       ///< the floor normal lies within 60° of the image's up (−y); cameras held upright
  unsigned seed = 1;              ///< fixed: the node is deterministic
  /// Of the planes with at least this share of the best plane's support, the lowest is the floor.
  /// 1: the best-supported plane (the cloud chain: its points have no normals, and on a cloud where
  /// the floor is a minority every random plane has about the same support, the lowest being junk).
  double min_support_of_best = 1.0;
  int refits =
      1;  ///< at most this many least-squares refits through the inliers (the chain: 1); stops when the inliers repeat
};

/// The lowest well-supported plane whose normal is within max_tilt_deg of the camera's up direction
/// (−y) and that lies below the camera; nullopt when fewer than 3 points or no such plane.
std::optional<Plane> ransac_ground(std::span<const Eigen::Vector3f> points, const RansacGroundOptions& options = {});

struct FloorFromDepthOptions {
  int normal_step = 3;  ///< depth px to each side for the central-difference normal (as the composite segmenter)
  int stride = 2;       ///< every 2nd pixel in u and v: ≈ 77 k candidates at 640 × 480
  RansacGroundOptions ransac{
      .min_support_of_best = 0.5,
      .refits = 16};  ///< the lowest of the planes with ≥ 50 % of the best support, refitted until its inliers repeat
};

/// The floor of one organised depth image (camera frame, metres), for the one-time calibration of a
/// sensor without extrinsics: RANSAC only over the pixels whose surface normal is within
/// max_tilt_deg of the image's up, and of the well-supported planes the lowest, because a table top
/// near the camera can hold more points than the floor (measured on five_people.pcd: over all points
/// the best plane was a bench 0.57 m below the camera, the floor was never drawn; over the upward-facing
/// points the floor 1.29 m below). Admitting planes down to 30 % of the best support picked planes tilted
/// 7–12° through part of the floor on two Kinect frames; one refit instead of refits to convergence
/// left 3–5° of a draw's tilt. nullopt when no such plane.
std::optional<Plane> floor_from_depth(const DepthImage& depth, const Eigen::Matrix3d& K,
                                      const FloorFromDepthOptions& options = {});

/// A sensor pose from its floor alone (the one-time calibration of a camera without extrinsics):
/// world z along the plane's normal, the floor at z = 0, the camera straight above the origin, world x
/// along the optical axis projected on the floor (the image's right when it looks straight down).
/// Yaw and position on the floor are arbitrary: one camera's floor cannot fix them.
Eigen::Isometry3d T_world_camera_from_ground(const Plane& ground);

}  // namespace edgescene::sensor::cloud
