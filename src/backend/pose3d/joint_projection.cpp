#include "backend/pose3d/joint_projection.hpp"

#include "backend/pose3d/simd_clones.hpp"

namespace edgescene::pose3d {

namespace {

// Distortion::jacobian and Distortion::distort at (x, y) (lens_polynomial.hpp); the identity and the
// point itself when the lens has no distortion, as those return then.
template <bool kDistorted>
inline void distortion_at(const ProjectionConstants& c, double x, double y, double Jd[2][2], double* xd, double* yd) {
  if constexpr (!kDistorted) {
    Jd[0][0] = 1, Jd[0][1] = 0, Jd[1][0] = 0, Jd[1][1] = 1;
    *xd = x, *yd = y;
  } else {
    const LensAt at = lens_at(c.lens, x, y);
    Jd[0][0] = at.J[0], Jd[0][1] = at.J[1], Jd[1][0] = at.J[2], Jd[1][1] = at.J[3];
    *xd = at.xd, *yd = at.yd;
  }
}

// Eigen's order: products with three terms sum left to right (column packets), except row 2 of
// R·X (a scalar reduction: R₂₀X₀ + (R₂₁X₁ + R₂₂X₂)); two-term sums cannot differ. Cloned itself
// (simd_clones.hpp): forced inline into a cloned caller, GCC 12 left the loop scalar.
template <bool kDistorted>
ES_AVX2_CLONES void project_all(const ProjectionConstants& c, const JointArrays& __restrict in,
                                ProjectedJoints* __restrict out) {
  for (int j = 0; j < kNumJoints; ++j) {
    const double X = in.x[j], Y = in.y[j], Z = in.z[j];
    const double xc = ((c.R[0][0] * X + c.R[0][1] * Y) + c.R[0][2] * Z) + c.t[0];
    const double yc = ((c.R[1][0] * X + c.R[1][1] * Y) + c.R[1][2] * Z) + c.t[1];
    const double zc = (c.R[2][0] * X + (c.R[2][1] * Y + c.R[2][2] * Z)) + c.t[2];
    const double iz = 1.0 / zc;
    const double nx = xc * iz, ny = yc * iz;
    const double D[2][3] = {{iz, 0, -nx * iz}, {0, iz, -ny * iz}};  // ∂xn/∂Xc
    double Jd[2][2], xd, yd;
    distortion_at<kDistorted>(c, nx, ny, Jd, &xd, &yd);
    double T1[2][2], T2[2][3], Jp[2][3], M[2][3];
    for (int r = 0; r < 2; ++r) {
      for (int k = 0; k < 2; ++k) T1[r][k] = c.K[r][0] * Jd[0][k] + c.K[r][1] * Jd[1][k];
      for (int k = 0; k < 3; ++k) T2[r][k] = T1[r][0] * D[0][k] + T1[r][1] * D[1][k];
      for (int k = 0; k < 3; ++k) Jp[r][k] = (T2[r][0] * c.R[0][k] + T2[r][1] * c.R[1][k]) + T2[r][2] * c.R[2][k];
      for (int k = 0; k < 3; ++k)
        M[r][k] = (Jp[r][0] * in.C[0][k][j] + Jp[r][1] * in.C[1][k][j]) + Jp[r][2] * in.C[2][k][j];
    }
    out->z[j] = zc;
    out->u[j] = (c.K[0][0] * xd + c.K[0][1] * yd) + c.K[0][2] * 1.0;
    out->v[j] = (c.K[1][0] * xd + c.K[1][1] * yd) + c.K[1][2] * 1.0;
    out->c00[j] = (M[0][0] * Jp[0][0] + M[0][1] * Jp[0][1]) + M[0][2] * Jp[0][2];
    out->c01[j] = (M[0][0] * Jp[1][0] + M[0][1] * Jp[1][1]) + M[0][2] * Jp[1][2];
    out->c10[j] = (M[1][0] * Jp[0][0] + M[1][1] * Jp[0][1]) + M[1][2] * Jp[0][2];
    out->c11[j] = (M[1][0] * Jp[1][0] + M[1][1] * Jp[1][1]) + M[1][2] * Jp[1][2];
  }
}

}  // namespace

JointArrays::JointArrays(const std::array<Joint3D, kNumJoints>& joints) {
  for (int j = 0; j < kNumJoints; ++j) {
    const Joint3D& J = joints[j];
    x[j] = J.pos.x(), y[j] = J.pos.y(), z[j] = J.pos.z();
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 3; ++k) C[r][k][j] = J.cov(r, k);
  }
}

ProjectionConstants::ProjectionConstants(const Camera& c) : lens(c.distortion) {
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 3; ++k) R[r][k] = c.R_camera_world()(r, k);
    t[r] = c.t_camera_world()[r];
  }
  for (int r = 0; r < 2; ++r)
    for (int k = 0; k < 3; ++k) K[r][k] = c.K()(r, k);
  distorted = !c.distortion.is_zero();
}

void project_joints(const ProjectionConstants& camera, const JointArrays& joints, ProjectedJoints* out) {
  const ProjectionConstants c = camera;  // a local copy: the loop then reads no memory it writes
  if (c.distorted)
    project_all<true>(c, joints, out);
  else
    project_all<false>(c, joints, out);
}

}  // namespace edgescene::pose3d
