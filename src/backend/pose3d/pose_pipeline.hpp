#pragma once
// The multi-view 3D human pose backend, composed:
// sync → association → triangulation → skeleton model → tracking → prediction → feedback projection.
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "backend/pose3d/feedback_builder.hpp"
#include "backend/pose3d/frame_set.hpp"
#include "core/feedback.hpp"
#include "core/person.hpp"
#include "core/rig.hpp"

namespace edgescene::pose3d {

struct PosePipelineOptions;  // pose_pipeline_options.hpp

struct StageTimings {
  double sync_ms = 0, associate_ms = 0, triangulate_ms = 0, skeleton_ms = 0, track_ms = 0, predict_ms = 0,
         feedback_ms = 0;
  double total_ms() const {
    return sync_ms + associate_ms + triangulate_ms + skeleton_ms + track_ms + predict_ms + feedback_ms;
  }
};

struct PoseFrameResult {
  Stamp stamp = 0;
  Persons3D fused;                 ///< tracked skeletons with stable ids (confirmed tracks only)
  Persons3D predicted;             ///< fused, advanced by the predicted pipeline delay
  std::vector<Feedback> feedback;  ///< one per rig camera, rig order
  int hypotheses = 0;              ///< cross-view hypotheses with ≥ 2 views
  StageTimings timings;
};

class PosePipeline {
 public:
  explicit PosePipeline(Rig rig);
  PosePipeline(Rig rig, const PosePipelineOptions& options);
  ~PosePipeline();
  PosePipeline(PosePipeline&&) noexcept;
  PosePipeline& operator=(PosePipeline&&) noexcept;

  /// Online: feed one camera's view; when the approximate-time sync completes a set, process it.
  /// Views of cameras missing from the rig are counted (`rejected_views`) and ignored.
  std::optional<PoseFrameResult> push(const PoseView& view);
  /// Offline: process one already synchronised frame set (rig order).
  PoseFrameResult process(const FrameSet& frames);

  void set_occlusion_query(OcclusionQuery query);
  /// With deferred_occlusion: the occlusion flags of the last frame set's predictions, for the next
  /// frame set's feedback. Call it after that feedback went out. Returns its time (ms); 0 when off.
  double refresh_occlusion();
  const Rig& rig() const;
  long rejected_views() const;
  /// Views the frame sync dropped: arrived after their frame set was emitted, or over its queue bound.
  long sync_dropped() const;
  /// Track births so far (ID switches are measured against ground truth in eval).
  long tracks_born() const;
  /// Each camera's current delay estimate (s), used to predict its feedback.
  std::vector<double> camera_delays() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace edgescene::pose3d
