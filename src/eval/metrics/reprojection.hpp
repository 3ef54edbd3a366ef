#pragma once
// Reprojection error between per-view 2D detections and fused 3D persons, per joint class (the
// paper's Table 1 metric: "reprojection error (px) per joint class between detected 2D poses and
// fused 3D poses"; the authors' code has no evaluation, docs/reference/original-system.md §8, so this is our
// definition).
//
// In each view, every 2D person is associated with at most one 3D person and vice versa
// (Hungarian on the mean pixel distance between the 2D keypoints and the projected 3D joints over
// the joints present in both); pairs whose mean distance exceeds `gate_px` stay unassociated. The
// error of an associated pair is the pixel distance per common joint.
#include <array>
#include <vector>

#include "core/person.hpp"
#include "core/rig.hpp"
#include "core/skeleton.hpp"

namespace edgescene::eval {

constexpr int kNumJointClasses = 8;  ///< JointClass values, kOther (neck, mid-hip) last

struct ReprojectionOptions {
  double gate_px = 50;         ///< max mean distance of an association (px); our choice, ~10× Table 1's errors
  double min_conf = 0;         ///< 2D keypoints with conf ≤ this are ignored
  int min_common_joints = 3;   ///< fewer shared joints: the pair cannot be associated
  bool skip_occluded = false;  ///< ignore 2D keypoints flagged occluded
  bool keep_samples = false;   ///< also keep every per-joint distance (for percentiles)
};

struct ReprojectionStats {
  std::array<double, kNumJointClasses> sum_px{};
  std::array<long, kNumJointClasses> count{};
  long persons_2d = 0;             ///< 2D persons seen
  long associated = 0;             ///< of those, associated with a 3D person
  std::vector<double> samples_px;  ///< every per-joint distance, when options.keep_samples

  void add(const ReprojectionStats& other);
  /// Mean error of one joint class (px); NaN when it has no samples.
  double mean_px(JointClass c) const;
  /// Mean over all samples of the seven named classes (Table 1's "Avg"; neck and mid-hip, which
  /// are derived joints, are reported under kOther only).
  double avg_px() const;
};

/// Errors of one synchronised frame. Views name their camera by id (rig.find); a view whose camera
/// is not in the rig throws std::invalid_argument.
ReprojectionStats reprojection_error(const Rig& rig, const std::vector<PoseView>& views,
                                     const std::vector<Person3D>& persons, const ReprojectionOptions& options = {});

}  // namespace edgescene::eval
