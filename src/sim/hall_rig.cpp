#include "sim/hall_rig.hpp"

#include "sim/factory_calibration.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>

#include "core/look_at.hpp"

namespace edgescene::sim {

namespace {

struct Mount {
  Eigen::Vector2d xy;
  bool long_wall;
  double along;  ///< 0..1 along the wall
};

// Camera mounts on the four walls, as many per wall as its share of the perimeter: walls 0 (x = 0)
// and 2 (x = X) are the y-long ones.
std::vector<Mount> wall_mounts(double X, double Y, const HallRigOptions& o) {
  const double perimeter = 2 * (X + Y);
  std::array<int, 4> per_wall{};
  per_wall[0] = per_wall[2] = static_cast<int>(std::lround(o.cameras * Y / perimeter));
  per_wall[1] = (o.cameras - 2 * per_wall[0]) / 2;
  per_wall[3] = o.cameras - per_wall[0] - per_wall[1] - per_wall[2];
  std::vector<Mount> mounts;
  for (int w = 0; w < 4; ++w)
    for (int i = 0; i < per_wall[w]; ++i) {
      const double f = (i + 0.5) / per_wall[w];
      Eigen::Vector2d xy;
      switch (w) {
        case 0:
          xy = {o.wall_inset, f * Y};
          break;
        case 1:
          xy = {f * X, Y - o.wall_inset};
          break;
        case 2:
          xy = {X - o.wall_inset, (1 - f) * Y};
          break;
        default:
          xy = {(1 - f) * X, o.wall_inset};
          break;
      }
      mounts.push_back({xy, w % 2 == 0, f});
    }
  return mounts;
}

// RGB-D mounts: on the long walls, nearest to the quarter points of the hall (alternating sides).
std::vector<int> rgbd_mounts(const std::vector<Mount>& mounts, double X, double Y, int count) {
  std::vector<int> rgbd;
  for (int k = 0; k < count; ++k) {
    const double target = (k / 2 + 1.0) / (count / 2 + 1.0 + (count % 2));
    const bool first_wall = k % 2 == 0;
    int best = -1;
    double bd = 1e9;
    for (int m = 0; m < static_cast<int>(mounts.size()); ++m) {
      if (!mounts[m].long_wall || std::count(rgbd.begin(), rgbd.end(), m)) continue;
      if ((mounts[m].xy.x() < X / 2) != first_wall) continue;
      const double d = std::abs(mounts[m].xy.y() / Y - target);
      if (d < bd) bd = d, best = m;
    }
    if (best < 0)  // fewer long-wall mounts than RGB-D cameras: take any remaining one
      for (int m = 0; m < static_cast<int>(mounts.size()) && best < 0; ++m)
        if (!std::count(rgbd.begin(), rgbd.end(), m)) best = m;
    rgbd.push_back(best);
  }
  return rgbd;
}

// An RGB-D sensor's depth (aligned to colour, as RealSense's align: same intrinsics, identity
// extrinsics) and thermal blocks.
SensorExtras rgbd_extras(const FactoryCalibration& cal, const HallRigOptions& o) {
  SensorExtras ex;
  SensorBlock depth;
  depth.image_size = o.image_size;
  depth.K = cal.K;
  depth.distortion = cal.distortion;
  ex.depth = depth;
  SensorBlock th;
  th.image_size = o.thermal_size;
  th.K << o.thermal_focal_px, 0, (o.thermal_size.x() - 1) / 2.0, 0, o.thermal_focal_px, (o.thermal_size.y() - 1) / 2.0,
      0, 0, 1;
  th.T_camera_sensor.translation() = Eigen::Vector3d(o.thermal_offset_x, 0, 0);
  ex.thermal = th;
  return ex;
}

}  // namespace

Rig make_hall_rig(const HallScene& scene, const HallRigOptions& o, RigExtras* extras) {
  if (o.cameras < 1 || o.rgbd < 0 || o.rgbd > o.cameras)
    throw std::invalid_argument("make_hall_rig: bad camera counts");
  const double X = scene.size.x(), Y = scene.size.y(), Z = scene.size.z() - o.mount_below_ceiling;
  const std::vector<Mount> mounts = wall_mounts(X, Y, o);
  const std::vector<int> rgbd = rgbd_mounts(mounts, X, Y, o.rgbd);
  std::mt19937_64 rng(o.seed);
  const Eigen::Vector2d centre(X / 2, Y / 2);
  Rig rig;
  for (int m = 0; m < static_cast<int>(mounts.size()); ++m) {
    const Eigen::Vector3d pos(mounts[m].xy.x(), mounts[m].xy.y(), Z);
    const Eigen::Vector2d aim = mounts[m].xy + o.aim_fraction * (centre - mounts[m].xy);
    const FactoryCalibration cal = factory_calibration(o.focal_px, o.image_size, 3, o.distortion, 0.25, rng);
    char id[16];
    std::snprintf(id, sizeof id, "cam_%02d", m);
    const bool is_rgbd = std::count(rgbd.begin(), rgbd.end(), m) > 0;
    rig.cameras.emplace_back(id, is_rgbd ? CameraKind::kRgbd : CameraKind::kRgb, o.image_size, cal.K, cal.distortion,
                             look_at(pos, {aim.x(), aim.y(), o.aim_height}));
    if (is_rgbd && extras) (*extras)[id] = rgbd_extras(cal, o);
  }
  return rig;
}

}  // namespace edgescene::sim
