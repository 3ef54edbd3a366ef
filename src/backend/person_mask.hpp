#pragma once
// Person points by geometry (ours; paper §3.3 removes persons from the map by their class only).
//
// The segmentation bleeds at silhouettes: the cells along a person's outline take the neighbouring
// class, so a cloud carries some of each person's own points labelled floor, chair or wall. Stored in
// the map, those remnants stand where people walk, and the feedback's occlusion test (≥ 2 occupied
// voxels between camera and joint) then flags visible joints as occluded. Measured in the simulated
// hall (docs/decisions.md): 72 % of all flags were on visible joints. The backend knows
// where the people are, as skeletons, so it marks every point inside a tracked person's body as a
// person point before integration: it still casts its free-space ray but is never stored.
#include <Eigen/Geometry>
#include <cstddef>
#include <vector>

#include "core/person.hpp"
#include "core/semantic_cloud.hpp"

namespace edgescene {

struct PersonMaskOptions {
  /// m around each fused bone and joint. The body is ≈ 0.34 m wide (≈ 0.17 m from the spine and the
  /// limbs' axes), plus the fused joints' error (≈ 2–3 cm) and the motion between the poses' stamp and
  /// the cloud's (< 1 frame set apart, ≈ 5 cm at walking speed). 0 disables the mask.
  double radius = 0.25;
  /// s: poses further than this from the cloud's stamp are not used (the people have moved on).
  double max_stamp_offset = 0.2;
  /// s of fused frame sets kept for clouds that reach the map late: the networked backend integrates
  /// clouds in slices between frame sets, so a slice may go in ~0.5 s after its stamp.
  double history = 2.0;
};

/// Sets the class row of every point of `cloud` (sensor frame, at pose T_world_sensor) that lies within
/// `radius` of a valid joint or bone (core bone_priors()) of any of `persons` (world frame) to one-hot
/// `person_class`. Returns how many points it changed. No I/O, no allocation beyond per-person boxes.
std::size_t mask_person_points(SemanticCloud& cloud, const Eigen::Isometry3d& T_world_sensor,
                               const std::vector<Person3D>& persons, int person_class,
                               const PersonMaskOptions& options = {});

}  // namespace edgescene
