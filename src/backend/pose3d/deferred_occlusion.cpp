#include "backend/pose3d/deferred_occlusion.hpp"

namespace edgescene::pose3d {

void DeferredOcclusion::refresh(int index, const Camera& camera, const std::vector<Person3D>& predicted,
                                const OcclusionQuery& query, const FeedbackOptions& o) {
  if (index < 0) return;
  if (static_cast<int>(flags_.size()) <= index) flags_.resize(static_cast<std::size_t>(index) + 1);
  auto& flags = flags_[static_cast<std::size_t>(index)];
  flags.clear();
  if (!query) return;
  // The very feedback this camera would get, flags included: the same joints are queried.
  for (const FeedbackPerson& p : build_feedback(predicted, camera, 0, 0, query, o).persons) {
    std::array<bool, kNumJoints>& f = flags[p.track_id];
    for (int j = 0; j < kNumJoints; ++j) f[j] = p.joints[j].occluded;
  }
}

void DeferredOcclusion::apply(int index, Feedback& fb) const {
  if (index < 0 || index >= static_cast<int>(flags_.size())) return;
  const auto& flags = flags_[static_cast<std::size_t>(index)];
  for (FeedbackPerson& p : fb.persons) {
    const auto it = flags.find(p.track_id);
    if (it == flags.end()) continue;
    for (int j = 0; j < kNumJoints; ++j)
      if (p.joints[j].valid()) p.joints[j].occluded = it->second[j];
  }
}

}  // namespace edgescene::pose3d
