#include "sim/scene_raycaster.hpp"

#include <algorithm>
#include <cmath>

#include "core/semantic_classes.hpp"

namespace edgescene::sim {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

// Does the ray come within r of the sphere centre before t_max? (cheap reject for bodies)
bool near_sphere(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& c, double r, double t_max) {
  const Eigen::Vector3d oc = c - o;
  const double t = std::clamp(oc.dot(d), 0.0, t_max);
  return (oc - t * d).squaredNorm() <= r * r;
}
}  // namespace

double intersect_box(const Eigen::Vector3d& o, const Eigen::Vector3d& inv_d, const Box& b) {
  double t0 = 0, t1 = kInf;
  for (int a = 0; a < 3; ++a) {
    double ta = (b.min[a] - o[a]) * inv_d[a], tb = (b.max[a] - o[a]) * inv_d[a];
    if (ta > tb) std::swap(ta, tb);
    if (std::isnan(ta) || std::isnan(tb)) {  // parallel to this slab and on its boundary plane
      if (o[a] < b.min[a] || o[a] > b.max[a]) return kInf;
      continue;
    }
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t0 <= t1 && t0 > 0 ? t0 : kInf;
}

SceneRaycaster::SceneRaycaster(const Eigen::Vector3d& room_size, std::vector<Box> boxes)
    : room_(room_size), boxes_(std::move(boxes)) {}

RayHit SceneRaycaster::cast_static(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const {
  RayHit h;
  const Eigen::Vector3d inv = d.cwiseInverse();
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0) continue;
    const double t = ((d[a] > 0 ? room_[a] : 0.0) - o[a]) * inv[a];
    if (t > 0 && t < h.t) {
      h.t = t;
      h.cls = a == 2 ? (d[a] > 0 ? semantic::kCeiling : semantic::kFloor) : semantic::kWall;
    }
  }
  for (const Box& b : boxes_) {
    const double t = intersect_box(o, inv, b);
    if (t < h.t) h.t = t, h.cls = b.cls;
  }
  return h;
}

double SceneRaycaster::cast_body(int i, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max) const {
  const BodyVolume& b = bodies_[i];
  if (!near_sphere(o, d, b.center, b.radius, t_max)) return kInf;
  double best = kInf;
  for (const Capsule& c : b.parts) {
    const double t = intersect_capsule(o, d, c);
    if (t > 0 && t < best && t < t_max) best = t;
  }
  return best;
}

RayHit SceneRaycaster::cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const {
  RayHit h = cast_static(o, d);
  for (int i = 0; i < static_cast<int>(bodies_.size()); ++i) {
    const double t = cast_body(i, o, d, h.t);
    if (t < h.t) h.t = t, h.cls = semantic::kPerson, h.person = i;
  }
  return h;
}

int SceneRaycaster::blocker(const Eigen::Vector3d& from, const Eigen::Vector3d& to, int own, double margin) const {
  const Eigen::Vector3d v = to - from;
  const double len = v.norm();
  if (len <= margin) return -1;
  const Eigen::Vector3d d = v / len, inv = d.cwiseInverse();
  const double t_max = len - margin;
  for (const Box& b : boxes_)
    if (intersect_box(from, inv, b) < t_max) return -2;
  for (int i = 0; i < static_cast<int>(bodies_.size()); ++i)
    if (i != own && cast_body(i, from, d, t_max) < t_max) return i;
  return -1;
}

bool SceneRaycaster::blocked(const Eigen::Vector3d& from, const Eigen::Vector3d& to, int own, double margin) const {
  return blocker(from, to, own, margin) != -1;
}

}  // namespace edgescene::sim
