#pragma once
// Every tunable of the pose backend, grouped by stage (defaults documented where each struct lives).
#include "backend/pose3d/association.hpp"
#include "backend/pose3d/feedback_builder.hpp"
#include "backend/pose3d/frame_sync.hpp"
#include "backend/pose3d/predictor.hpp"
#include "backend/pose3d/prepared_view.hpp"
#include "backend/pose3d/skeleton_model.hpp"
#include "backend/pose3d/tracker.hpp"
#include "backend/pose3d/triangulation.hpp"

namespace edgescene::pose3d {

struct PosePipelineOptions {
  SyncOptions sync;
  PrepareOptions prepare;
  AssociationOptions association;
  TriangulationOptions triangulation;
  SkeletonModelOptions skeleton;
  TrackerOptions tracker;
  PredictorOptions predictor;
  FeedbackOptions feedback;
  /// A person no track claims starts a track only when it was seen by at least this share of the
  /// cameras whose image it falls in (ours, view_support.hpp; 0 = off). Tracked persons are never
  /// dropped by it: an occluded person keeps its track.
  double min_birth_support = 0.4;
  /// The feedback takes occlusion flags computed by refresh_occlusion() after the previous frame set's
  /// feedback went out (deferred_occlusion.hpp): the ray casts leave the loop's critical path and the
  /// flags are one frame set old. Off: computed in process(), for this frame set's prediction.
  bool deferred_occlusion = false;
  /// With the body model (not absolute_bone_priors): the triangulation's limb check compares a tracked
  /// person's bones with its track's own lengths, after assignment (a new person: the priors scaled to
  /// its size). false: with the priors scaled to the person, inside the triangulation.
  bool limb_check_own_lengths = true;
};

}  // namespace edgescene::pose3d
