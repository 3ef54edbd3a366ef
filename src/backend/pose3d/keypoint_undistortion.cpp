#include "backend/pose3d/keypoint_undistortion.hpp"

#include "backend/pose3d/lens_polynomial.hpp"
#include "backend/pose3d/simd_clones.hpp"

namespace edgescene::pose3d {

namespace {

using Row = KeypointBatch::Row;

// Distortion::undistort for four keypoints in lockstep, lane by lane its start, steps and exits: a
// lane that has exited keeps its point and the Jacobian of its last step (blend) while the others
// iterate. Each iterate's distorted point and Jacobian come from one lens_at. No vector is passed or
// returned by value (GCC's -Wpsabi: their ABI differs between the clones).
using Lanes = double __attribute__((vector_size(32)));
using Mask = long long __attribute__((vector_size(32)));  // all ones where true
constexpr int kLanes = 4;

// *b = m ? a : *b, lane by lane.
ES_INLINE_INTO_CLONES void take_where(const Mask& m, const Lanes& a, Lanes* b) {
  *b = reinterpret_cast<Lanes>((reinterpret_cast<Mask>(a) & m) | (reinterpret_cast<Mask>(*b) & ~m));
}
ES_INLINE_INTO_CLONES bool none(const Mask& m) {
  long long any = 0;
  for (int k = 0; k < kLanes; ++k) any |= m[k];
  return any == 0;
}

ES_INLINE_INTO_CLONES void undistort_lanes(const Lens& l, const Lanes& xd, const Lanes& yd, Lanes* x_out, Lanes* y_out,
                                           Lanes J[4]) {
  const Lanes r2 = xd * xd + yd * yd;
  const Lanes den = 1 + r2 * (l.k1 + r2 * (l.k2 + r2 * l.k3));
  Lanes x = xd / den, y = yd / den;
  LensAtOf<Lanes> at = lens_at(l, x, y);
  Mask active = ~Mask{};
  for (int it = 0; it < 20; ++it) {
    const Lanes rx = at.xd - xd, ry = at.yd - yd;
    active &= ~(rx * rx + ry * ry < 1e-20);
    if (none(active)) break;
    const Lanes invdet = 1.0 / (at.J[0] * at.J[3] - at.J[2] * at.J[1]);
    const Lanes i00 = at.J[3] * invdet, i10 = -at.J[2] * invdet, i01 = -at.J[1] * invdet, i11 = at.J[0] * invdet;
    const Lanes sx = i00 * rx + i01 * ry, sy = i10 * rx + i11 * ry;
    take_where(active, x - sx, &x);
    take_where(active, y - sy, &y);
    active &= ~(sx * sx + sy * sy < 1e-16);
    if (none(active)) break;
    const LensAtOf<Lanes> next = lens_at(l, x, y);
    take_where(active, next.xd, &at.xd);
    take_where(active, next.yd, &at.yd);
    for (int k = 0; k < 4; ++k) take_where(active, next.J[k], &at.J[k]);
  }
  *x_out = x, *y_out = y;
  for (int k = 0; k < 4; ++k) J[k] = at.J[k];
}

}  // namespace

ES_AVX2_CLONES void normalize_keypoints(const Camera& camera, const Eigen::Matrix3d& K_inverse, KeypointBatch* b) {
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
  Row x = xd, y = yd, J[4];  // undistort without distortion: the point itself and the identity
  J[0].fill(1), J[1].fill(0), J[2].fill(0), J[3].fill(1);
  if (distorted) {
    std::array<int, kNumJoints> used;
    int n = 0;
    for (int i = 0; i < kNumJoints; ++i)
      if (b->use[i]) used[n++] = i;
    for (int g = 0; g < n; g += kLanes) {
      Lanes gx, gy, ux, uy, uJ[4];
      for (int k = 0; k < kLanes; ++k) {
        const int i = used[g + k < n ? g + k : g];  // lanes past the end repeat the group's first
        gx[k] = xd[i], gy[k] = yd[i];
      }
      undistort_lanes(lens, gx, gy, &ux, &uy, uJ);
      for (int k = 0; k < kLanes && g + k < n; ++k) {
        const int i = used[g + k];
        x[i] = ux[k], y[i] = uy[k];
        for (int c = 0; c < 4; ++c) J[c][i] = uJ[c][k];
      }
    }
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
