#include "sensor/cloud/ground_plane.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <random>
#include <vector>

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
  std::vector<std::pair<std::size_t, Plane>> found;  // (support, plane) of every admissible draw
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
    found.emplace_back(count, pl);
    best_count = std::max(best_count, count);
  }
  if (found.empty() || best_count == 0) return std::nullopt;
  // The lowest of the well-supported planes: a table or counter top near the camera can hold more
  // points than the farther floor (five_people.pcd: a bench 0.57 m below the camera won by support).
  std::optional<Plane> best;
  for (const auto& [count, pl] : found)
    if (double(count) >= o.min_support_of_best * double(best_count) && (!best || pl.d > best->d)) best = pl;
  // Refit on all inliers (least squares through their centroid), repeated: a draw that crosses the
  // floor at a slight tilt has only a strip of it within the band, and one refit through a strip
  // keeps most of the tilt; each refit widens the strip.
  Plane plane = *best;
  std::size_t last_m = 0;
  for (int round = 0; round < o.refits; ++round) {
    Eigen::Vector3f mean = Eigen::Vector3f::Zero();
    std::size_t m = 0;
    for (const auto& p : pts)
      if (std::abs(plane.height(p)) < tol) mean += p, ++m;
    if (m < 3 || m == last_m) break;  // converged: the same inliers give the same plane
    last_m = m;
    mean /= static_cast<float>(m);
    Eigen::Matrix3f cov = Eigen::Matrix3f::Zero();
    for (const auto& p : pts)
      if (std::abs(plane.height(p)) < tol) cov += (p - mean) * (p - mean).transpose();
    Eigen::Vector3f nrm = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3f>(cov).eigenvectors().col(0);
    if (nrm.dot(plane.n) < 0) nrm = -nrm;
    plane = Plane{nrm, -nrm.dot(mean)};
  }
  return plane;
}

std::optional<Plane> floor_from_depth(const DepthImage& depth, const Eigen::Matrix3d& K,
                                      const FloorFromDepthOptions& o) {
  if (depth.empty() || !depth.consistent() || depth.channels != 1) return std::nullopt;
  const double fx = K(0, 0), fy = K(1, 1), cx = K(0, 2), cy = K(1, 2);
  const auto valid = [&](int u, int v) {
    const float z = depth.at(u, v);
    return std::isfinite(z) && z > 0.3f && z < 12.f;
  };
  const auto point = [&](int u, int v) {
    const double z = depth.at(u, v);
    return Eigen::Vector3f(float((u - cx) / fx * z), float((v - cy) / fy * z), float(z));
  };
  const int s = std::max(1, o.normal_step), step = std::max(1, o.stride);
  const float cos_tilt = static_cast<float>(std::cos(o.ransac.max_tilt_deg * M_PI / 180));
  std::vector<Eigen::Vector3f> upward;
  for (int v = s; v < depth.height - s; v += step)
    for (int u = s; u < depth.width - s; u += step) {
      if (!valid(u, v) || !valid(u - s, v) || !valid(u + s, v) || !valid(u, v - s) || !valid(u, v + s)) continue;
      Eigen::Vector3f n = (point(u + s, v) - point(u - s, v)).cross(point(u, v + s) - point(u, v - s));
      const float len = n.norm();
      if (!(len > 1e-9f)) continue;
      if (std::abs(n.y()) / len > cos_tilt) upward.push_back(point(u, v));
    }
  return ransac_ground(upward, o.ransac);
}

Eigen::Isometry3d T_world_camera_from_ground(const Plane& ground) {
  const Eigen::Vector3d z = ground.n.cast<double>().normalized();  // world axes in camera coordinates
  Eigen::Vector3d x = Eigen::Vector3d::UnitZ() - z.z() * z;
  if (x.norm() < 1e-6) x = Eigen::Vector3d::UnitX() - z.x() * z;  // looking straight down
  x.normalize();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().row(0) = x.transpose();
  T.linear().row(1) = z.cross(x).transpose();
  T.linear().row(2) = z.transpose();
  T.translation() = Eigen::Vector3d(0, 0, ground.d / ground.n.cast<double>().norm());
  return T;
}

}  // namespace edgescene::sensor::cloud
