#pragma once
// The backend, composed (docs/reference/contract.md, data flow): 2.5D pose views → the multi-view pose pipeline
// (sync … feedback); semantic clouds → the voxel map; the map answers the feedback's occlusion queries
// and is published to clients at its own rate. Plain object, no threads: the caller (in-process loop,
// network adapter) decides when to push and when to ask for map updates.
#include <memory>
#include <optional>

#include "backend/map/integrate.hpp"
#include "backend/map/map_output.hpp"
#include "backend/map/occlusion_query.hpp"
#include "backend/map/voxel_map.hpp"
#include "backend/person_mask.hpp"
#include "backend/pose3d/pose_pipeline.hpp"
#include "backend/pose3d/pose_pipeline_options.hpp"
#include "core/person.hpp"
#include "core/rig.hpp"
#include "core/semantic_cloud.hpp"

namespace edgescene {

struct BackendNodeOptions {
  pose3d::PosePipelineOptions pose;  ///< pose backend (pose_pipeline_options.hpp)
  map::VoxelMapOptions map;          ///< 10 cm voxels, 16 classes
  map::IntegrateOptions integrate;   ///< ray-cast integration
  map::OcclusionOptions occlusion;   ///< k = 2 voxels
  map::MapOutputOptions output;      ///< ≤ 1 Hz map output
  bool occlusion_flags = true;       ///< paper Table 1 row 3: feedback joints carry map occlusion flags
  /// Cloud points inside the fused persons nearest the cloud's stamp are person points (person_mask.hpp).
  PersonMaskOptions person_mask;
};

struct CloudResult {
  bool accepted = false;  ///< false: unknown sensor id or class-count mismatch (counted)
  map::IntegrationStats stats;
  std::size_t masked_points = 0;  ///< points inside a fused person's body, integrated as person points
  double ms = 0;
};

class BackendNode {
 public:
  /// prior: the map to start from (e.g. the prior map of the empty building); empty map when null.
  BackendNode(Rig rig, const BackendNodeOptions& options = {}, const map::VoxelMap* prior = nullptr);
  ~BackendNode();
  BackendNode(BackendNode&&) noexcept;
  BackendNode& operator=(BackendNode&&) noexcept;

  /// One sensor's 2.5D poses; returns the fused result when the sync completes a frame set.
  std::optional<pose3d::PoseFrameResult> push(const PoseView& view);
  /// Offline: one already synchronised frame set (rig order).
  pose3d::PoseFrameResult process(const pose3d::FrameSet& frames);
  /// One sensor's semantic cloud (sensor frame), integrated with the rig's pose of that sensor.
  CloudResult push(const SemanticCloud& cloud);
  /// With pose.deferred_occlusion: the occlusion flags for the next frame set's feedback (call it after
  /// a frame set's feedback went out; PosePipeline::refresh_occlusion). Returns ms; 0 when off.
  double refresh_occlusion();
  /// The next map output for clients when one is due at `now`.
  std::optional<map::MapUpdate> map_update(Stamp now);

  const Rig& rig() const;
  const map::VoxelMap& map() const;
  map::VoxelMap& map();
  long rejected_views() const;
  long sync_dropped() const;  ///< PosePipeline::sync_dropped
  long rejected_clouds() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace edgescene
