#pragma once
// The one-time floor calibration a deployment does for a posed RGB-D sequence (TUM / ICL-NUIM /
// slambook layout): the sequences' worlds have an arbitrary "up" and origin, while the sensor layer
// wants world z up with the floor at z = 0 (its ground plane and the composite segmenter use it).
#include <Eigen/Geometry>

#include "eval/datasets/rgbd_sequence.hpp"

namespace edgescene::eval {

struct FloorCalibration {
  Eigen::Isometry3d align = Eigen::Isometry3d::Identity();  ///< sequence world → world with z up, floor z = 0
  std::size_t inliers = 0;  ///< pooled depth points within the last band of the fitted floor plane
  bool refined = false;     ///< false: the plane fit failed and only the initial estimate is used
};

/// Starts from the cameras' mean image-up direction and the low height percentile (rgbd_labels),
/// then refits a plane through the pooled depth of all frames (every 4th pixel) within shrinking bands
/// (25 → 3 cm) of that floor; it stops refining when the normal leaves 0.5 rad of the previous one
/// (the band has caught a wall). Reads at most `max_frames` depth images, evenly spaced over the
/// sequence (a TUM sequence has thousands; the floor does not need them). Needs the sequence's poses.
FloorCalibration calibrate_floor(const RgbdSequence& seq, std::size_t max_frames = 30);

}  // namespace edgescene::eval
