#pragma once
// The pose backend's ablation flags, the same on every command that runs it (eval table1 / shelf /
// pose2sim, bench pose, mocap): each turns one part of the default pipeline off.
#include "backend/pose3d/pose_pipeline_options.hpp"

namespace CLI {
class App;
}

namespace edgescene::apps {

struct PoseAblations {
  bool absolute_bone_priors = false;  ///< the original's absolute adult bone priors, not each track's own
  bool no_skeleton = false;           ///< no skeleton model
  bool no_temporal = false;           ///< no temporal factor in the skeleton model
  bool no_motion_filter = false;      ///< the original's joint velocities (TrackerOptions::motion_filter off)
  bool no_ground_contact = false;     ///< no ankle height factor in the skeleton model
};

/// --absolute-bone-priors, --no-skeleton, --no-temporal, --no-motion-filter, --no-ground-contact.
void add_pose_ablation_flags(CLI::App* command, PoseAblations& ablations);
/// Turns off in `options` what the flags say; leaves the rest as it is.
void apply_pose_ablations(const PoseAblations& ablations, pose3d::PosePipelineOptions& options);

}  // namespace edgescene::apps
