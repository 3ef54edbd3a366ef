#pragma once
// The OpenCV lens polynomial (Distortion::distort and Distortion::jacobian, core/camera.cpp) at one
// point, with the same expressions in the same order, so the array kernels that inline it
// (joint_projection, keypoint_undistortion) stay bit-identical to Camera. Both outputs share r² and the
// radial factor, computed once here.
#include "core/camera.hpp"

namespace edgescene::pose3d {

struct Lens {
  double k1 = 0, k2 = 0, k3 = 0, p1 = 0, p2 = 0;
  explicit Lens(const Distortion& d) : k1(d.k1), k2(d.k2), k3(d.k3), p1(d.p1), p2(d.p2) {}
};

/// T: double, or a GCC vector of doubles (the same operations lane by lane; by reference: -Wpsabi).
template <class T>
struct LensAtOf {
  T xd, yd;  ///< the distorted point
  T J[4];    ///< d distorted / d undistorted: (0,0), (0,1), (1,0), (1,1)
};
using LensAt = LensAtOf<double>;

template <class T>
inline LensAtOf<T> lens_at(const Lens& l, const T& x, const T& y) {
  const double k1 = l.k1, k2 = l.k2, k3 = l.k3, p1 = l.p1, p2 = l.p2;
  const T r2 = x * x + y * y;
  const T radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
  const T dradial_dr2 = k1 + r2 * (2 * k2 + 3 * r2 * k3);
  LensAtOf<T> o;
  o.xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
  o.yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
  o.J[0] = radial + x * dradial_dr2 * 2 * x + 2 * p1 * y + p2 * 6 * x;
  o.J[1] = x * dradial_dr2 * 2 * y + 2 * p1 * x + p2 * 2 * y;
  o.J[2] = y * dradial_dr2 * 2 * x + p1 * 2 * x + 2 * p2 * y;
  o.J[3] = radial + y * dradial_dr2 * 2 * y + p1 * 6 * y + 2 * p2 * x;
  return o;
}

}  // namespace edgescene::pose3d
