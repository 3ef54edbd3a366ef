// BackendNode: the pose pipeline and the semantic map behind one object (DESIGN.md data flow).
#include "backend/backend_node.hpp"

#include <chrono>

namespace edgescene {

struct BackendNode::Impl {
  Impl(Rig r, const BackendNodeOptions& o, const map::VoxelMap* prior)
      : options(o), pose(r, o.pose), voxels(prior ? *prior : map::VoxelMap(o.map)), integrator(o.integrate),
        publisher(o.output), rig(std::move(r)) {
    if (options.occlusion_flags) pose.set_occlusion_query(map::make_occlusion_query(voxels, options.occlusion));
  }
  BackendNodeOptions options;
  pose3d::PosePipeline pose;
  map::VoxelMap voxels;
  map::Integrator integrator;
  map::MapPublisher publisher;
  Rig rig;
  long rejected_clouds = 0;
};

BackendNode::BackendNode(Rig rig, const BackendNodeOptions& options, const map::VoxelMap* prior)
    : impl_(std::make_unique<Impl>(std::move(rig), options, prior)) {}
BackendNode::~BackendNode() = default;
BackendNode::BackendNode(BackendNode&&) noexcept = default;
BackendNode& BackendNode::operator=(BackendNode&&) noexcept = default;

std::optional<pose3d::PoseFrameResult> BackendNode::push(const PoseView& view) { return impl_->pose.push(view); }

pose3d::PoseFrameResult BackendNode::process(const pose3d::FrameSet& frames) { return impl_->pose.process(frames); }

CloudResult BackendNode::push(const SemanticCloud& cloud) {
  CloudResult r;
  const Camera* camera = impl_->rig.find(cloud.sensor_id);
  if (!camera || !cloud.consistent() || cloud.num_classes != impl_->voxels.num_classes()) {
    ++impl_->rejected_clouds;
    return r;
  }
  const auto t0 = std::chrono::steady_clock::now();
  r.stats = impl_->integrator.integrate(impl_->voxels, cloud, camera->T_world_camera());
  r.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  r.accepted = true;
  return r;
}

std::optional<map::MapUpdate> BackendNode::map_update(Stamp now) { return impl_->publisher.update(impl_->voxels, now); }

const Rig& BackendNode::rig() const { return impl_->rig; }
const map::VoxelMap& BackendNode::map() const { return impl_->voxels; }
map::VoxelMap& BackendNode::map() { return impl_->voxels; }
long BackendNode::rejected_views() const { return impl_->pose.rejected_views(); }
long BackendNode::rejected_clouds() const { return impl_->rejected_clouds; }

}  // namespace edgescene
