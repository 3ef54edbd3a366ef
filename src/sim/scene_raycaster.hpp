#pragma once
// Ray casting against the hall (room surfaces and object boxes) and the people's body volumes: the
// one geometric primitive behind depth, class labels, thermal images and joint visibility.
#include <Eigen/Core>
#include <limits>
#include <vector>

#include "sim/body_volume.hpp"
#include "sim/room_depth.hpp"  // Box

namespace edgescene::sim {

struct RayHit {
  double t = std::numeric_limits<double>::infinity();  ///< distance along the unit ray (m)
  int cls = -1;                                        ///< semantic class of the surface hit
  int person = -1;                                     ///< body index when a person was hit
  bool hit() const { return cls >= 0; }
};

class SceneRaycaster {
 public:
  /// room: inside of the hall [0, size]; boxes: the furniture and building elements.
  SceneRaycaster(const Eigen::Vector3d& room_size, std::vector<Box> boxes);

  void set_boxes(std::vector<Box> boxes) { boxes_ = std::move(boxes); }
  void set_bodies(std::vector<BodyVolume> bodies) { bodies_ = std::move(bodies); }
  const std::vector<BodyVolume>& bodies() const { return bodies_; }
  const std::vector<Box>& boxes() const { return boxes_; }
  const Eigen::Vector3d& room_size() const { return room_; }

  /// First hit of the ray o + t·d (d unit) against room and boxes.
  RayHit cast_static(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const;
  /// First hit against one body, closer than t_max (t = +inf when none).
  double cast_body(int body, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max) const;
  /// Everything: room, boxes and all bodies.
  RayHit cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const;
  /// True when something (a box, or a body other than `own_body`) lies on the segment from `from`
  /// to `to`, more than `margin` m before `to`. Room surfaces never block (both ends are inside).
  bool blocked(const Eigen::Vector3d& from, const Eigen::Vector3d& to, int own_body, double margin = 0.02) const;
  /// The body (≠ own_body) blocking the segment, −2 when a box blocks, −1 when nothing does.
  int blocker(const Eigen::Vector3d& from, const Eigen::Vector3d& to, int own_body, double margin = 0.02) const;

 private:
  Eigen::Vector3d room_;
  std::vector<Box> boxes_;
  std::vector<BodyVolume> bodies_;
};

/// Slab test: entry distance of the ray (inverse direction inv_d) into the box, +inf when missed or
/// when the origin is inside.
double intersect_box(const Eigen::Vector3d& o, const Eigen::Vector3d& inv_d, const Box& b);

}  // namespace edgescene::sim
