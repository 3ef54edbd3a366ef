#pragma once
// One person's joints projected into one camera all at once: pixel, camera depth and the pixel
// covariance J Σ Jᵀ through the projection Jacobian (distortion included), as arrays over the joints.
// The loop over the joints vectorises; every element is computed with the IEEE operations that
// Camera::to_camera, Camera::project_camera (with its Jacobian) and Eigen's J Σ Jᵀ use, in Eigen's
// order, so the results are bit-identical to projecting joint by joint (tests/backend/pose3d).
#include <array>

#include "backend/pose3d/lens_polynomial.hpp"
#include "core/camera.hpp"
#include "core/person.hpp"

namespace edgescene::pose3d {

struct ProjectedJoints {
  using Row = std::array<double, kNumJoints>;
  Row z;                   ///< camera depth; the other fields are meaningless where it is ≤ 0
  Row u, v;                ///< pixel
  Row c00, c01, c10, c11;  ///< pixel covariance (px²), as J Σ Jᵀ computes it
};

/// One person's joint positions and covariances as arrays over the joints: built once per person and
/// projected into every camera (the copy was a seventh of the projection's cost when made per camera).
struct JointArrays {
  using Row = std::array<double, kNumJoints>;
  Row x, y, z, C[3][3];
  explicit JointArrays(const std::array<Joint3D, kNumJoints>& joints);
};

/// The camera's constants (rotation, translation, intrinsics' top rows, distortion), read once per
/// camera instead of once per projected person.
struct ProjectionConstants {
  double R[3][3], t[3], K[2][3];
  Lens lens;
  bool distorted;
  explicit ProjectionConstants(const Camera& camera);
};

/// Projects every joint (valid or not: the caller picks) into the camera of `camera`.
void project_joints(const ProjectionConstants& camera, const JointArrays& joints, ProjectedJoints* out);

}  // namespace edgescene::pose3d
