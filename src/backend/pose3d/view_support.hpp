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
/// projects, at least `min_depth` m in front of the camera. 0 for a person without valid joints.
int cameras_in_view(const Person3D& person, const Rig& rig, double min_depth = 0.1);

}  // namespace edgescene::pose3d
