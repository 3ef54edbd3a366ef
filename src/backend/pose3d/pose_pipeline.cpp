#include "backend/pose3d/pose_pipeline.hpp"

#include <chrono>

#include "backend/pose3d/deferred_occlusion.hpp"
#include "backend/pose3d/epipolar_geometry.hpp"
#include "backend/pose3d/joint_projection.hpp"
#include "backend/pose3d/pose_pipeline_options.hpp"
#include "backend/pose3d/view_support.hpp"

namespace edgescene::pose3d {

namespace {
using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point& t) {
  const auto now = Clock::now();
  const double ms = std::chrono::duration<double, std::milli>(now - t).count();
  t = now;
  return ms;
}
}  // namespace

struct PosePipeline::Impl {
  Impl(Rig r, const PosePipelineOptions& o)
      : rig(std::move(r)),
        options(o),
        geometry(rig),
        sync(static_cast<int>(rig.size()), o.sync),
        tracker(o.tracker),
        delays(static_cast<int>(rig.size()), o.predictor) {}

  Rig rig;
  PosePipelineOptions options;
  EpipolarGeometry geometry;
  FrameSync sync;
  Tracker tracker;
  DelayEstimator delays;
  OcclusionQuery occlusion;
  DeferredOcclusion deferred;
  std::vector<Person3D> last_predicted;         ///< for refresh_occlusion (deferred_occlusion)
  std::vector<std::vector<Person3D>> last_own;  ///< per camera with its own delay, else empty
  bool refreshed = true;                        ///< refresh_occlusion() ran since the last frame set
  void refresh();
  long rejected = 0;
  double pending_sync_ms = 0;

  PoseFrameResult process(const FrameSet& frames);

  // The steps of process(), in order.
  std::vector<PreparedView> prepare_views(const FrameSet& frames, std::vector<double>* reported,
                                          std::vector<Stamp>* stamps);
  std::vector<Person3D> triangulate(const std::vector<PreparedView>& views, PoseFrameResult* result);
  std::vector<int> assign_tracks(std::vector<Person3D>* persons, Stamp stamp);
  void check_limbs(std::vector<Person3D>* persons, const std::vector<int>& assignment) const;
  void refine_skeletons(std::vector<Person3D>* persons, const std::vector<int>& assignment, Stamp stamp) const;
  void build_all_feedback(const std::vector<Stamp>& stamps, PoseFrameResult* result);
};

PoseFrameResult PosePipeline::Impl::process(const FrameSet& frames) {
  PoseFrameResult result;
  result.stamp = frames.stamp;
  result.timings.sync_ms = pending_sync_ms;
  pending_sync_ms = 0;
  auto t = Clock::now();

  std::vector<double> reported(rig.size(), -1);
  std::vector<Stamp> stamps(rig.size(), frames.stamp);
  const std::vector<PreparedView> views = prepare_views(frames, &reported, &stamps);
  std::vector<Person3D> persons = triangulate(views, &result);
  result.timings.associate_ms = ms_since(t) - result.timings.triangulate_ms;

  std::vector<int> assignment = assign_tracks(&persons, frames.stamp);
  check_limbs(&persons, assignment);
  result.timings.track_ms = ms_since(t);
  const std::vector<Person3D> measured = persons;  // before the skeleton model: the body models' input
  refine_skeletons(&persons, assignment, frames.stamp);
  result.timings.skeleton_ms = ms_since(t);

  result.fused.stamp = frames.stamp;
  result.fused.persons = tracker.update(persons, assignment, frames.stamp, &measured);
  result.timings.track_ms += ms_since(t);

  delays.update(reported);
  result.predicted.stamp = frames.stamp;
  result.predicted.persons =
      predict_persons(result.fused.persons, tracker, frames.stamp, delays.mean_delay(), options.predictor);
  result.timings.predict_ms = ms_since(t);

  build_all_feedback(stamps, &result);
  result.timings.feedback_ms = ms_since(t);
  return result;
}

// Views → rig cameras (by id when given, else by position); each camera's reported feedback delay and stamp.
std::vector<PreparedView> PosePipeline::Impl::prepare_views(const FrameSet& frames, std::vector<double>* reported,
                                                            std::vector<Stamp>* stamps) {
  std::vector<PreparedView> views;
  views.reserve(frames.views.size());
  for (std::size_t i = 0; i < frames.views.size(); ++i) {
    const PoseView& v = frames.views[i];
    const int cam = v.camera_id.empty() ? (i < rig.size() ? static_cast<int>(i) : -1) : rig.index_of(v.camera_id);
    if (cam < 0) {
      ++rejected;
      continue;
    }
    (*reported)[cam] = v.feedback_delay;
    if (v.stamp) (*stamps)[cam] = v.stamp;
    if (v.persons.empty()) continue;
    views.push_back(prepare_view(v, rig.cameras[cam], cam, options.prepare));
  }
  return views;
}

// Association and triangulation; result->timings.triangulate_ms receives the triangulation's share.
std::vector<Person3D> PosePipeline::Impl::triangulate(const std::vector<PreparedView>& views, PoseFrameResult* result) {
  const std::vector<Hypothesis> hyps = associate(views, geometry, options.association);
  for (const auto& h : hyps) result->hypotheses += h.observations.size() >= 2;
  auto t = Clock::now();
  TriangulationOptions triangulation = options.triangulation;
  if (!options.tracker.body.absolute_bone_priors) {
    triangulation.limb_check_scaled = true;
    // With each track's own lengths the limb check runs after assignment (check_limbs).
    if (options.limb_check_own_lengths) triangulation.limb_check = false;
  }
  std::vector<Person3D> persons = triangulate_all(hyps, views, rig, triangulation);
  result->timings.triangulate_ms = ms_since(t);
  return persons;
}

// Tracker assignment; drops duplicates of persons a track claims, and births too few of the cameras
// in view see (view_support.hpp).
std::vector<int> PosePipeline::Impl::assign_tracks(std::vector<Person3D>* persons, Stamp stamp) {
  std::vector<int> assignment = tracker.assign(*persons, stamp);
  std::vector<Person3D>& P = *persons;
  std::size_t kept = 0;
  for (std::size_t i = 0; i < P.size(); ++i) {
    if (assignment[i] == Tracker::kDuplicate) continue;
    const bool ghost = assignment[i] < 0 && options.min_birth_support > 0 &&
                       P[i].views < options.min_birth_support * cameras_in_view(P[i], rig);
    if (ghost) continue;
    P[kept] = std::move(P[i]);
    assignment[kept++] = assignment[i];
  }
  P.resize(kept);
  assignment.resize(kept);
  return assignment;
}

// The limb check against each track's own bone lengths (a new person: the priors scaled to its size),
// when triangulate() left it out.
void PosePipeline::Impl::check_limbs(std::vector<Person3D>* persons, const std::vector<int>& assignment) const {
  if (options.tracker.body.absolute_bone_priors || !options.limb_check_own_lengths) return;
  TriangulationOptions triangulation = options.triangulation;
  triangulation.limb_check_scaled = true;
  for (std::size_t i = 0; i < persons->size(); ++i) {
    const BoneLengths* own = assignment[i] >= 0 ? &tracker.tracks()[assignment[i]].bones : nullptr;
    inflate_limb_violations((*persons)[i], triangulation, own);
  }
}

void PosePipeline::Impl::refine_skeletons(std::vector<Person3D>* persons, const std::vector<int>& assignment,
                                          Stamp stamp) const {
  for (std::size_t i = 0; i < persons->size(); ++i) {
    Person3D& p = (*persons)[i];
    if (assignment[i] >= 0) {
      const SkeletonPrior prior = tracker.prior(assignment[i], stamp);
      refine_skeleton(p, &prior, options.skeleton);
    } else if (!options.tracker.body.absolute_bone_priors) {
      // A new person: the priors scaled to its size, as its track will start from.
      BodyModel body;
      body.initialise(p, options.tracker.body);
      body.update(p, options.tracker.body);
      const BoneLengths bones = body.lengths(options.tracker.body);
      SkeletonPrior prior;
      prior.bones = &bones;
      refine_skeleton(p, &prior, options.skeleton);
    } else {
      refine_skeleton(p, nullptr, options.skeleton);
    }
  }
}

// One feedback message per camera from the prediction at that camera's own delay.
void PosePipeline::Impl::build_all_feedback(const std::vector<Stamp>& stamps, PoseFrameResult* result) {
  result->feedback.reserve(rig.size());
  const bool defer = options.deferred_occlusion && occlusion;
  // A caller that never calls refresh_occlusion() still gets flags, one frame set old, at this cost here.
  if (defer && !refreshed) refresh();
  refreshed = !defer;
  if (defer) {
    last_predicted = result->predicted.persons;
    last_own.assign(rig.size(), {});
  }
  // The shared prediction's joints as arrays once for every camera that uses it.
  std::vector<JointArrays> shared_arrays;
  shared_arrays.reserve(result->predicted.persons.size());
  for (const Person3D& p : result->predicted.persons) shared_arrays.emplace_back(p.joints);
  for (std::size_t c = 0; c < rig.size(); ++c) {
    const double d = delays.delay(static_cast<int>(c));
    // Per-camera prediction only when this camera's delay differs from the shared one.
    const bool own = std::abs(d - delays.mean_delay()) > 1e-4;
    std::vector<Person3D> own_pred;  // a reference to the shared prediction otherwise: no copy per camera
    if (own) own_pred = predict_persons(result->fused.persons, tracker, result->stamp, d, options.predictor);
    const std::vector<Person3D>& pred = own ? own_pred : result->predicted.persons;
    std::vector<JointArrays> own_arrays;
    if (own)
      for (const Person3D& p : own_pred) own_arrays.emplace_back(p.joints);
    const std::vector<JointArrays>& arrays = own ? own_arrays : shared_arrays;
    const Camera& camera = rig.cameras[c];
    if (!defer) {
      result->feedback.push_back(build_feedback(pred, arrays, camera, stamps[c], d, occlusion, options.feedback));
      continue;
    }
    result->feedback.push_back(build_feedback(pred, arrays, camera, stamps[c], d, {}, options.feedback));
    deferred.apply(static_cast<int>(c), result->feedback.back());
    if (own) last_own[c] = pred;
  }
}

PosePipeline::PosePipeline(Rig rig) : PosePipeline(std::move(rig), PosePipelineOptions{}) {}
PosePipeline::PosePipeline(Rig rig, const PosePipelineOptions& options)
    : impl_(std::make_unique<Impl>(std::move(rig), options)) {}
PosePipeline::~PosePipeline() = default;
PosePipeline::PosePipeline(PosePipeline&&) noexcept = default;
PosePipeline& PosePipeline::operator=(PosePipeline&&) noexcept = default;

std::optional<PoseFrameResult> PosePipeline::push(const PoseView& view) {
  auto t = Clock::now();
  const int cam = impl_->rig.index_of(view.camera_id);
  if (cam < 0) {
    ++impl_->rejected;
    return std::nullopt;
  }
  std::optional<FrameSet> set = impl_->sync.push(cam, view);
  impl_->pending_sync_ms += ms_since(t);
  if (!set) return std::nullopt;
  for (std::size_t i = 0; i < set->views.size(); ++i) set->views[i].camera_id = impl_->rig.cameras[i].id;
  return impl_->process(*set);
}

PoseFrameResult PosePipeline::process(const FrameSet& frames) { return impl_->process(frames); }
void PosePipeline::set_occlusion_query(OcclusionQuery query) { impl_->occlusion = std::move(query); }
void PosePipeline::Impl::refresh() {
  for (std::size_t c = 0; c < rig.size(); ++c) {
    const bool own = c < last_own.size() && !last_own[c].empty();
    deferred.refresh(static_cast<int>(c), rig.cameras[c], own ? last_own[c] : last_predicted, occlusion,
                     options.feedback);
  }
  refreshed = true;
}

double PosePipeline::refresh_occlusion() {
  if (!impl_->options.deferred_occlusion || !impl_->occlusion || impl_->refreshed) return 0;
  auto t = Clock::now();
  impl_->refresh();
  return ms_since(t);
}
const Rig& PosePipeline::rig() const { return impl_->rig; }
long PosePipeline::rejected_views() const { return impl_->rejected; }
long PosePipeline::sync_dropped() const { return impl_->sync.dropped_late() + impl_->sync.dropped_overflow(); }
long PosePipeline::tracks_born() const { return impl_->tracker.births(); }
std::vector<double> PosePipeline::camera_delays() const {
  std::vector<double> d;
  for (std::size_t c = 0; c < impl_->rig.size(); ++c) d.push_back(impl_->delays.delay(static_cast<int>(c)));
  return d;
}

}  // namespace edgescene::pose3d
