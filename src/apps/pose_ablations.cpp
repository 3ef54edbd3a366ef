#include "apps/pose_ablations.hpp"

#include <CLI/CLI.hpp>

namespace edgescene::apps {

void add_pose_ablation_flags(CLI::App* c, PoseAblations& a) {
  c->add_flag("--absolute-bone-priors", a.absolute_bone_priors,
              "The skeleton model's bone factors take the original's absolute adult priors instead of each track's own "
              "lengths (ablation; backend/pose3d/body_model.hpp)");
  c->add_flag("--no-skeleton", a.no_skeleton, "Disable the skeleton model (ablation)");
  c->add_flag("--no-temporal", a.no_temporal, "Disable the skeleton model's temporal factor (ablation)");
  c->add_flag("--no-motion-filter", a.no_motion_filter,
              "Joint velocities from the last 3 differences and a fixed temporal sigma, as the original (ablation; "
              "TrackerOptions::motion_filter)");
  c->add_flag("--no-ground-contact", a.no_ground_contact,
              "Disable the skeleton model's ankle height factor (ablation)");
}

void apply_pose_ablations(const PoseAblations& a, pose3d::PosePipelineOptions& o) {
  if (a.absolute_bone_priors) o.tracker.body.absolute_bone_priors = true;
  if (a.no_skeleton) o.skeleton.enabled = false;
  if (a.no_temporal) o.skeleton.temporal = false;
  if (a.no_motion_filter) o.tracker.motion_filter = false;
  if (a.no_ground_contact) o.skeleton.ground_contact = false;
}

}  // namespace edgescene::apps
