// BackendNode: the pose pipeline and the semantic map behind one object (docs/reference/contract.md, data flow).
#include "backend/backend_node.hpp"

#include <chrono>
#include <cmath>
#include <deque>

namespace edgescene {

struct BackendNode::Impl {
  Impl(Rig r, const BackendNodeOptions& o, const map::VoxelMap* prior)
      : options(o),
        pose(r, o.pose),
        voxels(prior ? *prior : map::VoxelMap(o.map)),
        integrator(o.integrate),
        publisher(o.output),
        rig(std::move(r)) {
    if (options.occlusion_flags) pose.set_occlusion_query(map::make_occlusion_query(voxels, options.occlusion));
  }
  BackendNodeOptions options;
  pose3d::PosePipeline pose;
  map::VoxelMap voxels;
  map::Integrator integrator;
  map::MapPublisher publisher;
  Rig rig;
  long rejected_clouds = 0;
  /// Fused persons of the recent frame sets (stamp order, ≤ person_mask.history behind the newest),
  /// for the person mask of clouds that are integrated after their stamp's poses.
  std::deque<std::pair<Stamp, std::vector<Person3D>>> recent;
  void remember(const pose3d::PoseFrameResult& r) {
    if (options.person_mask.radius <= 0) return;
    recent.emplace_back(r.stamp, r.fused.persons);
    while (!recent.empty() && to_seconds(r.stamp - recent.front().first) > options.person_mask.history)
      recent.pop_front();
  }
  const std::vector<Person3D>* persons_at(Stamp stamp) const {
    const std::vector<Person3D>* best = nullptr;
    double best_dt = options.person_mask.max_stamp_offset;
    for (const auto& [s, persons] : recent) {
      const double dt = std::abs(to_seconds(s - stamp));
      if (dt <= best_dt) best_dt = dt, best = &persons;
    }
    return best;
  }
};

BackendNode::BackendNode(Rig rig, const BackendNodeOptions& options, const map::VoxelMap* prior)
    : impl_(std::make_unique<Impl>(std::move(rig), options, prior)) {}
BackendNode::~BackendNode() = default;
BackendNode::BackendNode(BackendNode&&) noexcept = default;
BackendNode& BackendNode::operator=(BackendNode&&) noexcept = default;

std::optional<pose3d::PoseFrameResult> BackendNode::push(const PoseView& view) {
  std::optional<pose3d::PoseFrameResult> r = impl_->pose.push(view);
  if (r) impl_->remember(*r);
  return r;
}

pose3d::PoseFrameResult BackendNode::process(const pose3d::FrameSet& frames) {
  pose3d::PoseFrameResult r = impl_->pose.process(frames);
  impl_->remember(r);
  return r;
}

CloudResult BackendNode::push(const SemanticCloud& cloud) {
  CloudResult r;
  const Camera* camera = impl_->rig.find(cloud.sensor_id);
  if (!camera || !cloud.consistent() || cloud.num_classes != impl_->voxels.num_classes()) {
    ++impl_->rejected_clouds;
    return r;
  }
  const auto t0 = std::chrono::steady_clock::now();
  SemanticCloud masked;
  if (const std::vector<Person3D>* persons = impl_->persons_at(cloud.stamp); persons && !persons->empty()) {
    masked = cloud;
    r.masked_points = mask_person_points(masked, camera->T_world_camera(), *persons,
                                         impl_->options.integrate.person_class, impl_->options.person_mask);
  }
  r.stats = impl_->integrator.integrate(impl_->voxels, r.masked_points ? masked : cloud, camera->T_world_camera());
  r.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  r.accepted = true;
  return r;
}

double BackendNode::refresh_occlusion() { return impl_->pose.refresh_occlusion(); }

std::optional<map::MapUpdate> BackendNode::map_update(Stamp now) { return impl_->publisher.update(impl_->voxels, now); }

const Rig& BackendNode::rig() const { return impl_->rig; }
const map::VoxelMap& BackendNode::map() const { return impl_->voxels; }
map::VoxelMap& BackendNode::map() { return impl_->voxels; }
long BackendNode::rejected_views() const { return impl_->pose.rejected_views(); }
long BackendNode::sync_dropped() const { return impl_->pose.sync_dropped(); }
long BackendNode::rejected_clouds() const { return impl_->rejected_clouds; }

}  // namespace edgescene
