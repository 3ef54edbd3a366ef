#pragma once
// Identity switches of a tracker against ground truth.
//
// Per frame, GT persons and predictions are matched one-to-one (Hungarian on the mean joint error
// over the joints valid in both), keeping pairs below `max_mean_error_m`. Per GT actor, the
// predicted id of its match is followed over the frames where it is matched; a switch is counted
// whenever that id differs from the one at the actor's previous matched frame (unmatched frames in
// between neither count nor reset, as in the CLEAR-MOT IDSW definition).
#include <Eigen/Core>
#include <vector>

#include "core/person.hpp"
#include "eval/metrics/shelf_joints.hpp"

namespace edgescene::eval {

/// A labelled pose in any joint set (GT and predictions must use the same one).
struct IdPose {
  int id = -1;
  Eigen::Matrix3Xd joints;  ///< 3 × J, metres
  std::vector<bool> valid;  ///< J flags; empty = all valid
};
IdPose id_pose(const Person3D& p);  ///< our 19 joints, valid = Joint3D::valid()
IdPose id_pose(const ShelfPose& p);

struct IdFrame {
  std::vector<IdPose> gt;
  std::vector<IdPose> pred;
};

struct IdSwitchOptions {
  double max_mean_error_m = 0.5;  ///< a match needs a mean joint error below this (task spec: 0.5 m)
};

struct ActorIdStats {
  int id = -1;
  int frames = 0;   ///< frames with GT
  int matched = 0;  ///< of those, matched to a prediction
  int switches = 0;
  std::vector<int> pred_ids;  ///< distinct predicted ids, in order of first appearance
};

struct IdSwitchResult {
  int switches = 0;
  int gt_instances = 0;  ///< Σ frames with GT over actors
  int matched = 0;
  std::vector<ActorIdStats> actors;  ///< ascending GT id
};

/// Mean distance (m) over joints valid in both; +inf when none are shared.
double mean_joint_error(const IdPose& a, const IdPose& b);

IdSwitchResult count_id_switches(const std::vector<IdFrame>& frames, const IdSwitchOptions& options = {});

}  // namespace edgescene::eval
