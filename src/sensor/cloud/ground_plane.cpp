#include "sensor/cloud/ground_plane.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <random>

namespace edgescene::sensor::cloud {

Plane ground_from_extrinsics(const Eigen::Isometry3d& T, double floor_z) {
  // height(p_c) = e_z · (R p_c + t) − floor_z = (Rᵀ e_z) · p_c + t_z − floor_z
  Plane pl;
  pl.n = (T.linear().transpose() * Eigen::Vector3d::UnitZ()).cast<float>();
  pl.d = static_cast<float>(T.translation().z() - floor_z);
  return pl;
}

std::optional<Plane> ransac_ground(std::span<const Eigen::Vector3f> pts, const RansacGroundOptions& o) {
  const std::size_t n = pts.size();
  if (n < 3) return std::nullopt;
  std::mt19937 rng(o.seed);
  std::uniform_int_distribution<std::size_t> pick(0, n - 1);
  const float cos_tilt = static_cast<float>(std::cos(o.max_tilt_deg * M_PI / 180));
  const float tol = static_cast<float>(o.inlier_distance);
  // Score on a fixed subsample of ≤ 4000 points: enough to rank planes, cheap per draw.
  const std::size_t stride = std::max<std::size_t>(1, n / 4000);
  std::optional<Plane> best;
  std::size_t best_count = 0;
  for (int it = 0; it < o.iterations; ++it) {
    const Eigen::Vector3f a = pts[pick(rng)], b = pts[pick(rng)], c = pts[pick(rng)];
    Eigen::Vector3f nrm = (b - a).cross(c - a);
    const float len = nrm.norm();
    if (!(len > 1e-6f)) continue;
    nrm /= len;
    if (nrm.y() > 0) nrm = -nrm;  // point "up" in the image (−y)
    if (-nrm.y() < cos_tilt) continue;
    Plane pl{nrm, -nrm.dot(a)};
    if (pl.d <= 0) continue;  // the camera (origin) must be above the plane
    std::size_t count = 0;
    for (std::size_t i = 0; i < n; i += stride) count += std::abs(pl.height(pts[i])) < tol;
    if (count > best_count) best_count = count, best = pl;
  }
  if (!best) return std::nullopt;
  // Refit on all inliers (least squares through their centroid).
  Eigen::Vector3f mean = Eigen::Vector3f::Zero();
  std::size_t m = 0;
  for (const auto& p : pts)
    if (std::abs(best->height(p)) < tol) mean += p, ++m;
  if (m < 3) return best;
  mean /= static_cast<float>(m);
  Eigen::Matrix3f cov = Eigen::Matrix3f::Zero();
  for (const auto& p : pts)
    if (std::abs(best->height(p)) < tol) cov += (p - mean) * (p - mean).transpose();
  Eigen::Vector3f nrm = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3f>(cov).eigenvectors().col(0);
  if (nrm.dot(best->n) < 0) nrm = -nrm;
  return Plane{nrm, -nrm.dot(mean)};
}

}  // namespace edgescene::sensor::cloud
