#pragma once
// Camera::normalize with its Jacobian for all keypoints of one detection: the inverse intrinsics and
// the final Jacobian inverse as loops over the keypoints (they vectorise), the undistortion's
// Gauss–Newton steps with Distortion::undistort's start and exits for four keypoints at a time in
// lockstep, the distorted point and lens Jacobian of each iterate from one evaluation (they share r²
// and the radial factor). Every value is computed with the IEEE operations of the one-keypoint form:
// bit-identical (tests/backend/pose3d).
#include <array>

#include "core/camera.hpp"
#include "core/skeleton.hpp"

namespace edgescene::pose3d {

struct KeypointBatch {
  using Row = std::array<double, kNumJoints>;
  Row u, v;                            ///< in: pixel
  std::array<bool, kNumJoints> use{};  ///< in: which entries to normalise (the others' outputs are meaningless)
  Row x, y;                            ///< out: undistorted normalised coordinates
  Row j00, j01, j10, j11;              ///< out: d normalised / d pixel, as Camera::normalize(px, &J) gives it
};

/// K_inverse = camera.K().inverse(), computed once per view by the caller.
void normalize_keypoints(const Camera& camera, const Eigen::Matrix3d& K_inverse, KeypointBatch* batch);

}  // namespace edgescene::pose3d
