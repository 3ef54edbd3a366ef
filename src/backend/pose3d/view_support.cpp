#include "backend/pose3d/view_support.hpp"

namespace edgescene::pose3d {

int cameras_in_view(const Person3D& person, const Rig& rig, double min_height_px) {
  constexpr double kMinDepth = 0.1, kPersonHeight = 1.7;  // m
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  if (person.joints[kMidHip].valid()) {
    centre = person.joints[kMidHip].pos;
  } else {
    int n = 0;
    for (const Joint3D& j : person.joints)
      if (j.valid()) centre += j.pos, ++n;
    if (n == 0) return 0;
    centre /= n;
  }
  int in_view = 0;
  for (const Camera& cam : rig.cameras) {
    const Eigen::Vector3d Xc = cam.to_camera(centre);
    if (Xc.z() >= kMinDepth && cam.K()(1, 1) * kPersonHeight >= min_height_px * Xc.z() &&
        cam.in_image(cam.project_camera(Xc)))
      ++in_view;
  }
  return in_view;
}

}  // namespace edgescene::pose3d
