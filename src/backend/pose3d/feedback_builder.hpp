#pragma once
// Semantic feedback: the predicted 3D skeletons projected into one camera, with the pixel covariance
// propagated through the analytic projection Jacobian (distortion included) and a per-joint occlusion
// flag from the map (docs/reference/original-system.md §4.3, without its pinhole-only projection).
#include <functional>
#include <vector>

#include "core/camera.hpp"
#include "core/feedback.hpp"
#include "core/person.hpp"

namespace edgescene::pose3d {

struct JointArrays;  // joint_projection.hpp

struct FeedbackOptions {
  double min_depth = 0.1;   ///< m: joints closer to / behind the camera are dropped (original)
  double image_margin = 0;  ///< px: joints projecting outside the image by more are dropped
};

using OcclusionQuery = std::function<bool(const Eigen::Vector3d& camera_center, const Eigen::Vector3d& joint)>;

/// Feedback for one camera. `occlusion` may be empty (no map yet): nothing is flagged then.
Feedback build_feedback(const std::vector<Person3D>& predicted, const Camera& camera, Stamp sensor_stamp,
                        double predicted_delay, const OcclusionQuery& occlusion, const FeedbackOptions& options = {});
/// The same with `arrays[i]` = JointArrays(predicted[i].joints) (joint_projection.hpp), built once for
/// all cameras by the caller.
Feedback build_feedback(const std::vector<Person3D>& predicted, const std::vector<JointArrays>& arrays,
                        const Camera& camera, Stamp sensor_stamp, double predicted_delay,
                        const OcclusionQuery& occlusion, const FeedbackOptions& options = {});

}  // namespace edgescene::pose3d
