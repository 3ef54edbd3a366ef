#pragma once
// Occlusion flags computed after a frame set's feedback went out, for the next frame set's feedback
// (PosePipelineOptions::deferred_occlusion; ours). The map's ray casts (20 cameras × 8 persons × 19
// joints ≈ 1.1 ms in the simulated hall) then leave the loop's critical path; the flags a sensor gets
// are one frame set (33 ms) old, taken at the previous prediction of the same track.
#include <array>
#include <unordered_map>
#include <vector>

#include "backend/pose3d/feedback_builder.hpp"
#include "core/camera.hpp"
#include "core/feedback.hpp"
#include "core/person.hpp"

namespace edgescene::pose3d {

class DeferredOcclusion {
 public:
  /// Flags of camera `index` for every predicted joint its feedback carries (build_feedback with the
  /// query), replacing what that camera had.
  void refresh(int index, const Camera& camera, const std::vector<Person3D>& predicted, const OcclusionQuery& query,
               const FeedbackOptions& options);
  /// Sets the flags known for fb's persons (by track id and joint). Joints of a track the last
  /// refresh did not see stay unflagged.
  void apply(int index, Feedback& fb) const;

 private:
  std::vector<std::unordered_map<int, std::array<bool, kNumJoints>>> flags_;  // per camera: track id → flags
};

}  // namespace edgescene::pose3d
