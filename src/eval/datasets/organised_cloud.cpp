#include "eval/datasets/organised_cloud.hpp"

#include <cmath>
#include <stdexcept>

namespace edgescene::eval {

namespace {

/// Least squares of y = a·x + b; returns false when x has no spread.
struct LineFit {
  double sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
  std::size_t n = 0;
  void add(double x, double y) { sx += x, sy += y, sxx += x * x, sxy += x * y, syy += y * y, ++n; }
  bool solve(double* a, double* b, double* sse) const {
    const double den = double(n) * sxx - sx * sx;
    if (n < 2 || !(den > 1e-12 * double(n) * double(n))) return false;
    *a = (double(n) * sxy - sx * sy) / den;
    *b = (sy - *a * sx) / double(n);
    *sse = std::max(0.0, syy - *a * sxy - *b * sy);  // Σ (y − a x − b)² at the optimum
    return true;
  }
};

}  // namespace

OrganisedRgbd rgbd_from_organised_cloud(const PointCloudData& cloud) {
  const int W = cloud.width, H = cloud.height;
  if (H <= 1 || W <= 1)
    throw std::invalid_argument("organised cloud expected (height > 1), got " + std::to_string(W) + " x " +
                                std::to_string(H));
  const std::size_t n = std::size_t(W) * H;
  if (cloud.points.size() != n)
    throw std::invalid_argument("organised cloud: point count does not match width x height");
  if (cloud.colors.size() != n)
    throw std::invalid_argument("organised cloud: no colour per point (an RGB-D cloud is needed)");
  OrganisedRgbd out;
  out.rgb = ImageU8(W, H, 3);
  out.depth = DepthImage(W, H, 1, 0.f);
  LineFit fu, fv;
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const std::size_t i = std::size_t(v) * W + u;
      for (int c = 0; c < 3; ++c) out.rgb.at(u, v, c) = cloud.colors[i][c];
      const Eigen::Vector3f& p = cloud.points[i];
      if (!p.allFinite() || !(p.z() > 0)) continue;
      out.depth.at(u, v) = p.z();
      fu.add(double(p.x()) / p.z(), u);
      fv.add(double(p.y()) / p.z(), v);
    }
  out.fit_points = fu.n;
  double fx, cx, fy, cy, eu, ev;
  if (fu.n < 100 || !fu.solve(&fx, &cx, &eu) || !fv.solve(&fy, &cy, &ev))
    throw std::invalid_argument("organised cloud: too few finite points to fit the intrinsics (" +
                                std::to_string(fu.n) + ")");
  out.K << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  out.fit_rms_px = std::sqrt((eu + ev) / double(2 * fu.n));
  return out;
}

}  // namespace edgescene::eval
