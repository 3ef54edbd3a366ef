#pragma once
// How many cameras should see a 3D person: negative evidence against ghosts (ours). Cross-view
// association can join detections of different people that happen to agree in a few views into a
// person that stands where nobody is. A real person is detected by most cameras whose image it falls
// in; such a ghost by few of them. Measured in the simulated hall (docs/pose.md "Ghost births"):
// 99 % of the real persons were seen by ≥ 50 % of the cameras in view, 72 % of the ghosts by < 40 %.
#include "core/person.hpp"
#include "core/rig.hpp"

namespace edgescene::pose3d {

/// Cameras of `rig` in whose image the person's centre (mid-hip, else the mean of its valid joints)
/// projects, at least 0.1 m in front, and near enough that a 1.7 m person would be ≥ `min_height_px`
/// tall there (f_y · 1.7 / z). The last condition keeps cameras a detector cannot see the person from
/// out of the count: in a 60 m long factory hall the cameras at the far end still have the person in
/// their image, but at 12 px. 20 px: CenterNet's smallest person boxes (sim/perception_model.hpp).
/// 0 for a person without valid joints.
int cameras_in_view(const Person3D& person, const Rig& rig, double min_height_px = 20);

}  // namespace edgescene::pose3d
