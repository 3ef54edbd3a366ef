#include "backend/pose3d/keypoint_undistortion.hpp"

#include "backend/pose3d/lens_polynomial.hpp"

namespace edgescene::pose3d {

namespace {

using Row = KeypointBatch::Row;

// Distortion::undistort at (xd, yd): the same start, steps and exits; J receives the Jacobian of the
// last step. Each iterate's distorted point and Jacobian come from one lens_at.
void undistort(const Lens& l, double xd, double yd, double* x_out, double* y_out, double J[4]) {
  const double r2 = xd * xd + yd * yd;
  const double den = 1 + r2 * (l.k1 + r2 * (l.k2 + r2 * l.k3));
  double x = xd / den, y = yd / den;
  LensAt at = lens_at(l, x, y);
  for (int it = 0; it < 20; ++it) {
    const double rx = at.xd - xd, ry = at.yd - yd;
    if (rx * rx + ry * ry < 1e-20) break;
    // Eigen's 2×2 inverse: 1 / (J₀₀J₁₁ − J₁₀J₀₁) times the adjugate.
    const double invdet = 1.0 / (at.J[0] * at.J[3] - at.J[2] * at.J[1]);
    const double i00 = at.J[3] * invdet, i10 = -at.J[2] * invdet, i01 = -at.J[1] * invdet, i11 = at.J[0] * invdet;
    const double sx = i00 * rx + i01 * ry, sy = i10 * rx + i11 * ry;
    x -= sx;
    y -= sy;
    if (sx * sx + sy * sy < 1e-16) break;
    at = lens_at(l, x, y);
  }
  *x_out = x, *y_out = y;
  for (int k = 0; k < 4; ++k) J[k] = at.J[k];
}

}  // namespace

void normalize_keypoints(const Camera& camera, const Eigen::Matrix3d& K_inverse, KeypointBatch* b) {
  const Eigen::Matrix3d Ki = K_inverse;  // a local copy: the loops then read no memory they write
  const Eigen::Matrix3d& K = camera.K();
  Row xd, yd;
  // h = K⁻¹ (u, v, 1): rows 0 and 1 summed left to right, row 2 as Eigen reduces it.
  for (int i = 0; i < kNumJoints; ++i) {
    const double u = b->u[i], v = b->v[i];
    const double hx = (Ki(0, 0) * u + Ki(0, 1) * v) + Ki(0, 2) * 1.0;
    const double hy = (Ki(1, 0) * u + Ki(1, 1) * v) + Ki(1, 2) * 1.0;
    const double hz = Ki(2, 0) * u + (Ki(2, 1) * v + Ki(2, 2) * 1.0);
    xd[i] = hx / hz;
    yd[i] = hy / hz;
  }
  const Distortion& d = camera.distortion;
  const Lens lens(d);
  const bool distorted = !d.is_zero();
  Row x, y, J[4];
  for (int i = 0; i < kNumJoints; ++i) {
    double Ji[4] = {1, 0, 0, 1};  // undistort without distortion: the point itself and the identity
    x[i] = xd[i], y[i] = yd[i];
    if (distorted && b->use[i]) undistort(lens, xd[i], yd[i], &x[i], &y[i], Ji);
    for (int k = 0; k < 4; ++k) J[k][i] = Ji[k];
  }
  // The normalisation's Jacobian: (K₂ₓ₂ J_d)⁻¹.
  const double k00 = K(0, 0), k01 = K(0, 1), k10 = K(1, 0), k11 = K(1, 1);
  KeypointBatch& o = *b;
  o.x = x, o.y = y;
  for (int i = 0; i < kNumJoints; ++i) {
    const double a00 = k00 * J[0][i] + k01 * J[2][i], a01 = k00 * J[1][i] + k01 * J[3][i];
    const double a10 = k10 * J[0][i] + k11 * J[2][i], a11 = k10 * J[1][i] + k11 * J[3][i];
    const double invdet = 1.0 / (a00 * a11 - a10 * a01);
    o.j00[i] = a11 * invdet;
    o.j10[i] = -a10 * invdet;
    o.j01[i] = -a01 * invdet;
    o.j11[i] = a00 * invdet;
  }
}

}  // namespace edgescene::pose3d
