#include "backend/person_mask.hpp"

#include <algorithm>

#include "core/skeleton.hpp"

namespace edgescene {
namespace {

double segment_distance_sq(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& p) {
  const Eigen::Vector3d d = b - a;
  const double len_sq = d.squaredNorm();
  const double t = len_sq > 0 ? std::clamp((p - a).dot(d) / len_sq, 0.0, 1.0) : 0.0;
  return (a + t * d - p).squaredNorm();
}

Eigen::AlignedBox3d body_box(const Person3D& person, double radius) {
  Eigen::AlignedBox3d box;
  for (const Joint3D& j : person.joints)
    if (j.valid()) box.extend(j.pos);
  if (!box.isEmpty()) box.min().array() -= radius, box.max().array() += radius;
  return box;
}

/// True when point `p` (world frame) is within `radius` of a valid joint or bone of `person`.
bool inside_person(const Person3D& person, const Eigen::Vector3d& p, double radius) {
  const double r2 = radius * radius;
  for (const Joint3D& j : person.joints)
    if (j.valid() && (j.pos - p).squaredNorm() < r2) return true;
  for (const Bone& b : bone_priors()) {
    const Joint3D& ja = person.joints[b.a];
    const Joint3D& jb = person.joints[b.b];
    if (ja.valid() && jb.valid() && segment_distance_sq(ja.pos, jb.pos, p) < r2) return true;
  }
  return false;
}

}  // namespace

std::size_t mask_person_points(SemanticCloud& cloud, const Eigen::Isometry3d& T_world_sensor,
                               const std::vector<Person3D>& persons, int person_class,
                               const PersonMaskOptions& options) {
  if (options.radius <= 0 || persons.empty() || !cloud.consistent() || person_class < 0 ||
      person_class >= cloud.num_classes)
    return 0;
  std::vector<Eigen::AlignedBox3d> boxes;
  boxes.reserve(persons.size());
  Eigen::AlignedBox3d all;  // most points (floor, walls, furniture) lie outside every body: one test
  for (const Person3D& p : persons) {
    boxes.push_back(body_box(p, options.radius));
    if (!boxes.back().isEmpty()) all.extend(boxes.back());
  }
  if (all.isEmpty()) return 0;
  std::size_t masked = 0;
  const auto classes = static_cast<std::size_t>(cloud.num_classes);
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    const Eigen::Vector3d w = T_world_sensor * cloud.points[i].cast<double>();
    if (!w.allFinite() || !all.contains(w)) continue;
    bool inside = false;
    for (std::size_t k = 0; k < persons.size() && !inside; ++k)
      inside = !boxes[k].isEmpty() && boxes[k].contains(w) && inside_person(persons[k], w, options.radius);
    if (!inside) continue;
    float* row = cloud.probs.data() + i * classes;
    std::fill(row, row + classes, 0.0f);
    row[person_class] = 1.0f;
    ++masked;
  }
  return masked;
}

}  // namespace edgescene
