#pragma once
// The volume of a person's body as capsules around the skeleton's bones, for ray casting (depth,
// class labels, thermal, and which joints another body hides). Radii are adult anthropometry
// (torso ≈ 0.34 m wide, upper arm ≈ 0.1 m, thigh ≈ 0.16 m thick) scaled with the body.
#include <Eigen/Core>
#include <vector>

#include "core/person.hpp"

namespace edgescene::sim {

struct Capsule {
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
  double radius = 0.05;
};

struct BodyVolume {
  std::vector<Capsule> parts;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  ///< bounding sphere of all parts
  double radius = 0;
};

/// 13 capsules: head, torso, shoulder and hip girdles, upper arms, forearms, thighs, shins.
/// `scale` is the person's body size (1 ≈ 1.75 m tall).
BodyVolume body_volume(const Person3D& person, double scale = 1.0);

/// Ray (origin o, unit direction d) against a capsule: distance along the ray of the first hit at
/// t > 0, or a negative value when it misses.
double intersect_capsule(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Capsule& c);

}  // namespace edgescene::sim
