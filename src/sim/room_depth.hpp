#pragma once
// A furnished room rendered as a depth camera sees it, with per-pixel ground-truth classes, and the
// semantic point cloud a sensor would send from it (5 cm voxel filter, 16-class probabilities).
// Used by the map benchmark (one 848×480 depth frame of a furnished room, generated in code so the benchmark needs no
// data set) and by the map tests.
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "core/semantic_cloud.hpp"

namespace edgescene::sim {

struct Box {
  Eigen::Vector3d min, max;
  int cls = 0;  ///< semantic class (core/semantic_classes.hpp)
};

/// An axis-aligned room (its inside: floor z = min.z, ceiling z = max.z, four walls) with boxes in it.
struct RoomScene {
  Eigen::Vector3d room_min{0, 0, 0}, room_max{6, 5, 3};
  std::vector<Box> boxes;
};

/// 6 × 5 × 3 m room with a table, four chairs, a cabinet, a computer, a lamp, a bin, a box, a door,
/// a window and one standing person (mapping_anchors.md §2.2 uses a room of this size).
RoomScene furnished_room();

struct DepthCameraOptions {
  int width = 848, height = 480;  ///< D455 depth at 848×480
  double fx = 425, fy = 425;      ///< px; D455-like (mapping_anchors.md §2.2)
  double cx = 423.5, cy = 239.5;
  double min_depth = 0.3, max_depth = 8;  ///< m; beyond max_depth the pixel is invalid
  double noise_sigma_z2 = 0;              ///< depth noise σ = k·z² (m); 0.005 ≈ D455 (mapping_anchors.md)
  std::uint32_t seed = 1;
};

struct DepthFrame {
  int width = 0, height = 0;
  std::vector<float> depth;        ///< z along the optical axis (m), 0 = invalid; row-major
  std::vector<std::int8_t> label;  ///< ground-truth class per pixel, −1 = invalid
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
  DepthCameraOptions camera;
};

/// The benchmark view: 2.6 m high near one wall of furnished_room(), looking down across the room.
Eigen::Isometry3d d455_bench_pose();

/// Ray-casts the scene (first hit per pixel).
DepthFrame render_depth(const RoomScene& scene, const Eigen::Isometry3d& T_world_camera,
                        const DepthCameraOptions& options = {});

struct SemanticCloudOptions {
  double voxel = 0.05;     ///< m; paper §3.3 / docs/reference/original-system.md §3.9 sensor-side voxel filter
  float true_prob = 0.7f;  ///< probability on the ground-truth class; the rest is spread at random
  int num_classes = semantic::kNumClasses;
  std::uint32_t seed = 7;
};

/// Back-projects the frame, keeps one centroid per 5 cm voxel (sensor frame, as the sensor does) and
/// gives each point a class distribution peaked at its majority ground-truth class.
SemanticCloud to_semantic_cloud(const DepthFrame& frame, const SemanticCloudOptions& options = {});

}  // namespace edgescene::sim
