#pragma once
// Decoding one person's joint heatmaps (real MoveNet output or the simulator's) into 17 COCO keypoints
// in colour-image pixels, each with a confidence and a 2×2 pixel covariance from the heatmap's shape
// around the peak.
#include "core/person.hpp"
#include "sensor/joint_heatmaps.hpp"

namespace edgescene::sensor {

struct HeatmapDecoderOptions {
  /// A joint whose peak heat is ≤ this is missing (conf 0). docs/reference/original-system.md §3.4: part threshold
  /// 0.30.
  double min_confidence = 0.30;
  /// Heat below this is ignored in the covariance moments. docs/reference/original-system.md §3.1: hm_cov_thresh 0.05.
  double cov_threshold = 0.05;
  /// Half size (cells) of the square window of the covariance moments. docs/reference/original-system.md uses 15 on its
  /// 64×48 SimpleBaselines maps; MoveNet's 48×48 blobs are a few cells wide, and a smaller window
  /// keeps a neighbour's blob out (chosen, not measured).
  int cov_window = 5;
  /// Floor on each principal σ of the covariance, in grid cells (chosen: a quarter cell, the
  /// resolution of the original's ±0.25 refinement).
  double min_sigma_cells = 0.25;
  /// MoveNet's distance weighting heat / (d + 1.8) around the coarse location (docs/reference/peers.md §2).
  double coarse_distance_bias = 1.8;
};

/// 17 COCO keypoints (Neck/MidHip left empty: the backend derives them), score = mean valid conf,
/// box = keypoint extent, track_id copied. Peak: argmax (distance-weighted around `coarse` when set);
/// sub-cell position from `offsets` when present, else a quadratic fit to the log heat of the 3×3 neighbourhood
/// (exact for a sampled Gaussian, correlated or not). Covariance: heat-weighted second moments about that position in a
/// small window, principal σ floored, mapped to pixels through grid_to_image.
/// Throws std::invalid_argument when the heatmaps are not consistent().
Person2D decode_heatmaps(const JointHeatmaps& heatmaps, const HeatmapDecoderOptions& options = {});

/// The sub-cell peak and grid-unit covariance of one joint plane (what decode_heatmaps does per joint,
/// before the mapping to pixels). `coarse` NaN = none; `offsets_yx` null = none (else 2 planes dy, dx).
struct GridPeak {
  Eigen::Vector2d pos = Eigen::Vector2d::Zero();  ///< (gx, gy) in cells
  double conf = 0;
  Eigen::Matrix2d cov = Eigen::Matrix2d::Identity();  ///< cells²
};
GridPeak decode_plane(const float* heat, int width, int height, const Eigen::Vector2f& coarse, const float* offset_y,
                      const float* offset_x, const HeatmapDecoderOptions& options = {});

}  // namespace edgescene::sensor
