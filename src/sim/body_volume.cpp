#include "sim/body_volume.hpp"

#include <algorithm>
#include <cmath>

namespace edgescene::sim {

BodyVolume body_volume(const Person3D& p, double s) {
  BodyVolume v;
  auto J = [&](int j) { return p.joints[j].pos; };
  auto cap = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r) { v.parts.push_back({a, b, r * s}); };
  const Eigen::Vector3d head = 0.5 * (J(kLEar) + J(kREar));
  const Eigen::Vector3d neck = 0.5 * (J(kLShoulder) + J(kRShoulder));
  const Eigen::Vector3d pelvis = 0.5 * (J(kLHip) + J(kRHip));
  cap(head, head + (head - neck).normalized() * 0.04 * s, 0.10);              // head
  cap(pelvis + (neck - pelvis) * 0.15, neck - (neck - pelvis) * 0.12, 0.14);  // torso
  cap(J(kLShoulder), J(kRShoulder), 0.06);                                    // shoulder girdle
  cap(J(kLHip), J(kRHip), 0.09);                                              // hips
  cap(J(kLShoulder), J(kLElbow), 0.05);
  cap(J(kRShoulder), J(kRElbow), 0.05);
  cap(J(kLElbow), J(kLWrist), 0.04);
  cap(J(kRElbow), J(kRWrist), 0.04);
  cap(J(kLHip), J(kLKnee), 0.075);
  cap(J(kRHip), J(kRKnee), 0.075);
  cap(J(kLKnee), J(kLAnkle), 0.055);
  cap(J(kRKnee), J(kRAnkle), 0.055);
  cap(neck, head, 0.05);  // neck
  Eigen::Vector3d lo = v.parts[0].a, hi = lo;
  for (const auto& c : v.parts)
    for (const auto& e : {c.a, c.b})
      lo = lo.cwiseMin(e - Eigen::Vector3d::Constant(c.radius)),
      hi = hi.cwiseMax(e + Eigen::Vector3d::Constant(c.radius));
  v.center = 0.5 * (lo + hi);
  v.radius = 0.5 * (hi - lo).norm();
  return v;
}

// Inigo Quilez' analytic ray–capsule intersection (iquilezles.org, "intersectors"), unit direction.
double intersect_capsule(const Eigen::Vector3d& ro, const Eigen::Vector3d& rd, const Capsule& c) {
  const Eigen::Vector3d ba = c.b - c.a, oa = ro - c.a;
  const double baba = ba.dot(ba), bard = ba.dot(rd), baoa = ba.dot(oa), rdoa = rd.dot(oa), oaoa = oa.dot(oa);
  const double r2 = c.radius * c.radius;
  auto sphere = [&](const Eigen::Vector3d& oc) {
    const double b = rd.dot(oc), h = b * b - (oc.dot(oc) - r2);
    return h > 0 ? -b - std::sqrt(h) : -1.0;
  };
  const double a = baba - bard * bard;
  if (a > 1e-12) {
    const double b = baba * rdoa - baoa * bard, cc = baba * oaoa - baoa * baoa - r2 * baba;
    const double h = b * b - a * cc;
    if (h < 0) return -1;  // misses the infinite cylinder, hence the capsule
    const double t = (-b - std::sqrt(h)) / a;
    const double y = baoa + t * bard;
    if (y > 0 && y < baba) return t;
    return sphere(y <= 0 ? oa : Eigen::Vector3d(ro - c.b));
  }
  // Ray parallel to the axis (or a point capsule): the nearer end cap.
  const double t1 = sphere(oa), t2 = sphere(ro - c.b);
  if (t1 < 0) return t2;
  if (t2 < 0) return t1;
  return std::min(t1, t2);
}

}  // namespace edgescene::sim
