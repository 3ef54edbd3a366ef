#pragma once
// Semantic clouds from RGB-D frames without a segmentation network (none is shipped: docs/reference/peers.md §2):
// classes are assigned geometrically — a point near the floor height whose surface normal points up is "floor",
// everything else "other" with a low confidence. This is a stand-in so that the map can be built from
// the real sequences; it is not a segmentation.
#include <Eigen/Geometry>

#include "core/semantic_cloud.hpp"
#include "eval/datasets/rgbd_sequence.hpp"

namespace edgescene::eval {

struct RgbdCloudOptions {
  double voxel = 0.05;                       ///< m; paper §3.3 sensor-side voxel filter
  double min_depth = 0.3, max_depth = 12.0;  ///< m; docs/reference/original-system.md §3.9
  double floor_band = 0.08;                  ///< m around the floor height
  double floor_normal_cos = 0.9;             ///< |n·up| above this counts as horizontal
  float floor_prob = 0.8f;                   ///< confidence of a geometric floor label
  float other_prob = 0.4f;                   ///< confidence of "other" (most mass stays spread: unknown)
};

/// Heights (along up) of the valid pixels of every frame, every `stride`-th pixel; their low
/// percentile estimates the floor height of the sequence.
double estimate_floor_height(const RgbdSequence& seq, const Eigen::Vector3d& up, double percentile = 0.02,
                             int stride = 4);

/// Back-projects one depth image (camera frame), labels it geometrically and keeps one centroid per
/// `voxel` cell (the majority label wins), as a sensor would send it.
SemanticCloud rgbd_semantic_cloud(const DepthImage& depth, const RgbdIntrinsics& K,
                                  const Eigen::Isometry3d& T_world_camera, const Eigen::Vector3d& up,
                                  double floor_height, const RgbdCloudOptions& options = {});

}  // namespace edgescene::eval
