#pragma once
// Small synthetic scenes for the pose backend's unit tests: a ring of cameras and standing persons.
#include <random>

#include "core/look_at.hpp"
#include "core/person.hpp"
#include "core/rig.hpp"

namespace edgescene::test {

/// `n` cameras on a circle of radius r at height h, looking at (0, 0, 1).
inline Rig ring_rig(int n, double r = 4.0, double h = 2.5) {
  Rig rig;
  Eigen::Matrix3d K;
  K << 800, 0, 640, 0, 800, 360, 0, 0, 1;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n;
    const Eigen::Vector3d c(r * std::cos(a), r * std::sin(a), h);
    const Eigen::Isometry3d T = look_at(c, Eigen::Vector3d(0, 0, 1));
    rig.cameras.emplace_back("cam" + std::to_string(i), CameraKind::kRgb, Eigen::Vector2i(1280, 720), K, Distortion{},
                             T);
  }
  return rig;
}

/// A standing person (19 joints, metres) at ground position (x, y) facing +x rotated by `yaw`.
inline Person3D standing_person(double x, double y, double yaw = 0) {
  // Local frame: x forward, y left, z up.
  const std::array<Eigen::Vector3d, kNumJoints> local = {{
      {0.10, 0.00, 1.62},                       // nose
      {0.08, 0.03, 1.66}, {0.08, -0.03, 1.66},  // eyes
      {0.00, 0.08, 1.63}, {0.00, -0.08, 1.63},  // ears
      {0.00, 0.18, 1.45}, {0.00, -0.18, 1.45},  // shoulders
      {0.00, 0.22, 1.17}, {0.00, -0.22, 1.17},  // elbows
      {0.05, 0.22, 0.93}, {0.05, -0.22, 0.93},  // wrists
      {0.00, 0.10, 0.95}, {0.00, -0.10, 0.95},  // hips
      {0.02, 0.11, 0.51}, {0.02, -0.11, 0.51},  // knees
      {0.00, 0.11, 0.07}, {0.00, -0.11, 0.07},  // ankles
      {0.00, 0.00, 1.45}, {0.00, 0.00, 0.95},   // neck, mid-hip
  }};
  const Eigen::Matrix3d R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Person3D p;
  for (int j = 0; j < kNumJoints; ++j) {
    p.joints[j].pos = R * local[j] + Eigen::Vector3d(x, y, 0);
    p.joints[j].conf = 1;
  }
  p.score = 1;
  return p;
}

/// Projects persons into a camera: COCO-17 keypoints (Neck/MidHip left for the backend to derive).
inline PoseView project_view(const Camera& cam, const std::vector<Person3D>& persons, Stamp stamp, double noise_px = 0,
                             std::mt19937* rng = nullptr) {
  PoseView v;
  v.camera_id = cam.id;
  v.stamp = stamp;
  std::normal_distribution<double> n(0, 1);
  for (const Person3D& p : persons) {
    Person2D d;
    for (int j = 0; j < kNumCocoJoints; ++j) {
      const auto px = cam.project(p.joints[j].pos);
      if (!px || !cam.in_image(*px)) continue;
      d.keypoints[j].px = *px;
      if (rng && noise_px > 0) d.keypoints[j].px += noise_px * Eigen::Vector2d(n(*rng), n(*rng));
      d.keypoints[j].conf = 0.9;
      d.keypoints[j].cov = Eigen::Matrix2d::Identity() * std::max(1.0, noise_px * noise_px);
    }
    d.update_score_and_box();
    if (d.num_valid() > 0) v.persons.push_back(d);
  }
  return v;
}

}  // namespace edgescene::test
