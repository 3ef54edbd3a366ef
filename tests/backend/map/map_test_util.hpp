#pragma once
// Synthetic clouds for the map tests (planes and boxes of points with a chosen class), the sensor pose
// the integration tests share, and a comparison of two maps.
#include <Eigen/Geometry>

#include <algorithm>
#include <string>

#include "backend/map/voxel_map.hpp"
#include "core/semantic_cloud.hpp"

namespace edgescene::map::test {

/// Points on the axis-aligned rectangle x = x0 (y in [y0,y1], z in [z0,z1]) every `step` metres,
/// expressed in the sensor frame of T_world_sensor, labelled `cls` with probability `p`.
inline void add_x_plane(SemanticCloud& c, const Eigen::Isometry3d& T_world_sensor, double x0, double y0, double y1,
                        double z0, double z1, int cls, float p = 0.8f, double step = 0.05) {
  const Eigen::Isometry3d T_sw = T_world_sensor.inverse();
  for (double y = y0; y <= y1 + 1e-9; y += step)
    for (double z = z0; z <= z1 + 1e-9; z += step)
      c.push_back_label((T_sw * Eigen::Vector3d(x0, y, z)).cast<float>(), cls, p);
}

/// A solid box of points (every `step`), labelled `cls`.
inline void add_box(SemanticCloud& c, const Eigen::Isometry3d& T_world_sensor, const Eigen::Vector3d& lo,
                    const Eigen::Vector3d& hi, int cls, float p = 0.8f, double step = 0.05) {
  const Eigen::Isometry3d T_sw = T_world_sensor.inverse();
  for (double x = lo.x(); x <= hi.x() + 1e-9; x += step)
    for (double y = lo.y(); y <= hi.y() + 1e-9; y += step)
      for (double z = lo.z(); z <= hi.z() + 1e-9; z += step)
        c.push_back_label((T_sw * Eigen::Vector3d(x, y, z)).cast<float>(), cls, p);
}

/// The integration tests' sensor pose.
inline const Eigen::Isometry3d kSensor = [] {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(0.05, 0.05, 1.05);  // world = sensor axes, 1 m up
  return T;
}();

/// Occupied voxels with argmax `cls` whose centre lies in the box [lo, hi].
inline int count_class_in(const VoxelMap& m, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int cls) {
  int n = 0;
  for (VoxelMap::Slot s = 0; s < m.size(); ++s) {
    const Eigen::Vector3d c = m.center_of(m.index(s));
    if ((c.array() >= lo.array()).all() && (c.array() <= hi.array()).all() && m.occupied(s) &&
        m.best_class(s).cls == cls)
      ++n;
  }
  return n;
}

// Everything a map stores except the per-frame stamp (walks also stamp the prior voxels they cross).
inline bool same_map(const VoxelMap& a, const VoxelMap& b, std::string* why) {
  if (a.size() != b.size()) return *why = "sizes " + std::to_string(a.size()) + " / " + std::to_string(b.size()), false;
  for (VoxelMap::Slot s = 0; s < a.size(); ++s) {
    const VoxelMap::Slot t = b.find_key(a.key(s));
    if (t == VoxelMap::kNoSlot) return *why = "voxel missing", false;
    const VoxelState &x = a.state(s), &y = b.state(t);
    const auto ca = a.codes(s), cb = b.codes(t);
    if (x.occupancy != y.occupancy || x.count != y.count || x.flags != y.flags ||
        !std::equal(ca.begin(), ca.end(), cb.begin()) || a.geometry(s).mean != b.geometry(t).mean)
      return *why = "voxel differs", false;
  }
  return true;
}

}  // namespace edgescene::map::test
