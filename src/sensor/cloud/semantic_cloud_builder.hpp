#pragma once
// The sensor's semantic point cloud chain (paper §3.2, docs/reference/original-system.md §3.9), stage by stage:
// depth → points → 5 cm voxel filter → statistical outlier removal → projection into the segmentation
// (bilinear + tempered softmax) → ground plane (extrinsics, or RANSAC) → detection-box fusion with
// Euclidean clustering. Output: a SemanticCloud in the sensor (camera) frame.
#include <Eigen/Geometry>
#include <optional>

#include "core/image.hpp"
#include "core/semantic_cloud.hpp"
#include "sensor/class_logits.hpp"
#include "sensor/cloud/depth_points.hpp"
#include "sensor/cloud/detection_fusion.hpp"
#include "sensor/cloud/ground_plane.hpp"
#include "sensor/cloud/logit_projection.hpp"
#include "sensor/cloud/outlier_filter.hpp"
#include "sensor/cloud/voxel_filter.hpp"
#include "sensor/detection.hpp"

namespace edgescene::sensor {

struct SemanticCloudOptions {
  cloud::DepthPointsOptions depth;
  cloud::VoxelFilterOptions voxel;
  cloud::OutlierFilterOptions outliers;
  bool remove_outliers = true;  ///< docs/reference/original-system.md §3.9 step 3
  cloud::LogitProjectionOptions logits;
  cloud::RansacGroundOptions ransac;
  double floor_band = 0.13;        ///< m; |height| below this is floor (docs/reference/original-system.md §3.9 step 4)
  float floor_confidence = 0.99f;  ///< floor points: 0.99 on floor (original: one-hot, which gives log 0, §9 bug 6)
  cloud::DetectionFusionOptions fusion;
  int num_classes = semantic::kNumClasses;
  /// Threads for the per-point stages (back-projection, voxel filter, outlier kNN queries, logit
  /// projection, detection fusion), one pool of helpers for the whole call; overrides
  /// the stages' own `threads`. 1 (default) = single-threaded: the node's cloud runs beside the CNNs at 1 Hz.
  /// ≤ 0 = the hardware's thread count. Results are bit-identical for every value.
  int threads = 1;
};

struct SemanticCloudInput {
  const DepthImage* depth = nullptr;                ///< metres, aligned with the colour image (required)
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();  ///< pinhole of the depth image (= colour when aligned)
  const ClassLogits* logits = nullptr;              ///< null or empty: every point starts uniform
  const Detections* detections = nullptr;           ///< boxes in colour-image pixels (null: none)
  /// Sensor pose (camera → world, world z up, floor at z = floor_z); nullopt: RANSAC ground plane.
  std::optional<Eigen::Isometry3d> T_world_camera;
  double floor_z = 0;
  /// Depth pixels per colour pixel (logits and boxes are in colour pixels); 1 when aligned at colour size.
  double colour_to_depth = 1.0;
};

struct SemanticCloudStats {
  std::size_t pixels = 0, invalid_depth = 0, points = 0, voxels = 0, inliers = 0, floor = 0, fused = 0, cleared = 0;
  std::size_t knn_fallback = 0;  ///< outlier-filter queries that needed the KD-tree fallback (isolated points)
  int threads = 1;               ///< threads the kNN queries ran on
  bool ransac = false, ground_found = false;
  // Stage times (ms).
  double points_ms = 0, voxel_ms = 0, outlier_ms = 0, project_ms = 0, ground_ms = 0, fusion_ms = 0, total_ms = 0;
};

/// Runs the chain. Throws std::invalid_argument on a missing or malformed depth image or logits.
SemanticCloud build_semantic_cloud(const SemanticCloudInput& input, const SemanticCloudOptions& options = {},
                                   SemanticCloudStats* stats = nullptr);

}  // namespace edgescene::sensor
