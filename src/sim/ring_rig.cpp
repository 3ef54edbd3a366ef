#include "sim/ring_rig.hpp"

#include "sim/factory_calibration.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>

namespace edgescene::sim {

SceneArea ceiling_ring_area(int cameras, const RingRigOptions& o) {
  const double side =
      std::clamp(o.area_side_at_20 * std::sqrt(std::max(cameras, 1) / 20.0), o.area_side_min, o.area_side_max);
  SceneArea area;
  area.half_extent = Eigen::Vector2d::Constant(side / 2);
  return area;
}

Rig make_ceiling_ring_rig(int cameras, const RingRigOptions& o) {
  if (cameras < 1) throw std::invalid_argument("make_ceiling_ring_rig: need at least one camera");
  const SceneArea area = ceiling_ring_area(cameras, o);
  const double h = area.half_extent.x() + o.wall_margin;  // half side of the room (walls)
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  Rig rig;
  for (int i = 0; i < cameras; ++i) {
    // Walk along the square's perimeter (length 8h), starting at the middle of the first wall.
    double s = std::fmod((i + 0.5) * 8 * h / cameras, 8 * h);
    const int wall = static_cast<int>(s / (2 * h));
    const double u = s - wall * 2 * h - h;  // −h … h along the wall
    Eigen::Vector2d xy;
    switch (wall) {
      case 0:
        xy = {h, u};
        break;
      case 1:
        xy = {-u, h};
        break;
      case 2:
        xy = {-h, -u};
        break;
      default:
        xy = {u, -h};
        break;
    }
    const double height = (i % 2 == 0) ? o.height_max : o.height_min;  // alternate: varied baselines
    const Eigen::Vector3d pos(xy.x() + area.center.x(), xy.y() + area.center.y(), area.floor_z + height);
    const Eigen::Vector3d target(area.center.x() + o.aim_jitter * unit(rng), area.center.y() + o.aim_jitter * unit(rng),
                                 area.floor_z + o.aim_height);
    const FactoryCalibration cal =
        factory_calibration(o.focal_px, o.image_size, 4, o.distortion, o.distortion_spread, rng);
    const Eigen::Matrix3d& K = cal.K;
    Distortion d = cal.distortion;
    d.p1 *= 1 + o.distortion_spread * unit(rng);
    d.p2 *= 1 + o.distortion_spread * unit(rng);
    char id[16];
    std::snprintf(id, sizeof id, "cam_%02d", i);
    rig.cameras.emplace_back(id, o.kind, o.image_size, K, d, look_at(pos, target));
  }
  return rig;
}

Rig transform_rig(const Rig& rig, const Eigen::Isometry3d& T_new_old) {
  Rig out = rig;
  for (auto& cam : out.cameras) cam.set_T_world_camera(T_new_old * cam.T_world_camera());
  return out;
}

Rig select_cameras(const Rig& rig, int count) {
  const int n = static_cast<int>(rig.size());
  if (count >= n) return rig;
  if (count < 1) throw std::invalid_argument("select_cameras: need at least one camera");
  Rig out;
  for (int i = 0; i < count; ++i) out.cameras.push_back(rig.cameras[static_cast<std::size_t>(i * n / count)]);
  return out;
}

int count_views_seeing(const Rig& rig, const Eigen::Vector3d& X, double margin_px) {
  int n = 0;
  for (const auto& cam : rig.cameras) {
    const auto px = cam.project(X, 0.1);
    if (px && cam.in_image(*px, -margin_px)) ++n;
  }
  return n;
}

SceneArea estimate_covered_area(const Rig& rig, int min_views, double floor_z, double step) {
  if (rig.size() == 0) throw std::invalid_argument("estimate_covered_area: empty rig");
  min_views = std::min<int>(min_views, static_cast<int>(rig.size()));
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e18), hi = -lo;
  for (const auto& cam : rig.cameras) {
    lo = lo.cwiseMin(cam.center().head<2>());
    hi = hi.cwiseMax(cam.center().head<2>());
  }
  // A point counts when a whole standing person there is seen by enough cameras; only inside the
  // cameras' bounding box (the room), not behind the walls that the cameras hang on.
  auto covered = [&](const Eigen::Vector2d& xy) {
    if ((xy.array() < lo.array()).any() || (xy.array() > hi.array()).any()) return false;
    for (double z : {0.1, 1.7}) {
      int n = 0;
      for (const auto& cam : rig.cameras) {
        const auto px = cam.project(Eigen::Vector3d(xy.x(), xy.y(), floor_z + z), 0.1);
        if (px && cam.in_image(*px)) ++n;
      }
      if (n < min_views) return false;
    }
    return true;
  };
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  int count = 0;
  for (double x = lo.x(); x <= hi.x(); x += step)
    for (double y = lo.y(); y <= hi.y(); y += step)
      if (covered({x, y})) {
        sum += Eigen::Vector2d(x, y);
        ++count;
      }
  if (count == 0) throw std::runtime_error("estimate_covered_area: no floor point is seen by enough cameras");
  SceneArea area;
  area.floor_z = floor_z;
  area.center = sum / count;
  // Grow a square around the centre while its border stays covered.
  double half = 0;
  for (double next = step;; next += step) {
    bool ok = true;
    for (double t = -next; t <= next + 1e-9 && ok; t += step)
      ok = covered(area.center + Eigen::Vector2d(t, -next)) && covered(area.center + Eigen::Vector2d(t, next)) &&
           covered(area.center + Eigen::Vector2d(-next, t)) && covered(area.center + Eigen::Vector2d(next, t));
    if (!ok) break;
    half = next;
  }
  area.half_extent = Eigen::Vector2d::Constant(half);
  return area;
}

}  // namespace edgescene::sim
