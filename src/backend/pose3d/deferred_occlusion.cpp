#include "backend/pose3d/deferred_occlusion.hpp"

namespace edgescene::pose3d {

void DeferredOcclusion::refresh(int index, const Camera& camera, const std::vector<Person3D>& predicted,
                                const OcclusionQuery& query, const FeedbackOptions& o) {
  if (index < 0) return;
  if (static_cast<int>(flags_.size()) <= index) flags_.resize(static_cast<std::size_t>(index) + 1);
  auto& flags = flags_[static_cast<std::size_t>(index)];
  flags.clear();
  if (!query) return;
  const Eigen::Vector3d center = camera.center();
  for (const Person3D& p : predicted) {
    std::array<bool, kNumJoints>& f = flags[p.id];
    f.fill(false);
    for (int j = 0; j < kNumJoints; ++j) {
      const Joint3D& J = p.joints[j];
      if (!J.valid()) continue;
      const Eigen::Vector3d Xc = camera.to_camera(J.pos);
      if (Xc.z() < o.min_depth || !camera.in_image(camera.project_camera(Xc), o.image_margin)) continue;
      f[j] = query(center, J.pos);
    }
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
