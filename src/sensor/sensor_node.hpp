#pragma once
// Everything that runs on one smart edge sensor, composed (paper §3.1–3.2): detection (~1 Hz, keypoint-
// tracked crops in between), batched top-down pose, feedback fusion, 2.5D keypoints, and the semantic
// point cloud at its own rate. process(SensorFrame) runs the CNNs; process(HeatmapFrame) enters at the
// heatmap stage (the simulator) and runs the same code from there on.
#include <memory>
#include <optional>

#include "core/camera.hpp"
#include "core/feedback.hpp"
#include "core/person.hpp"
#include "core/semantic_cloud.hpp"
#include "sensor/sensor_frame.hpp"

namespace edgescene::sensor {

struct SensorNodeOptions;  // sensor_node_options.hpp
class PersonDetector;      // CNN (and thermal) detectors
class PoseEstimator;       // batched top-down pose network → JointHeatmaps
class Segmenter;           // image → ClassLogits

struct SensorTimings {
  double detect_ms = 0, pose_ms = 0, fusion_ms = 0, depth_ms = 0, segment_ms = 0, cloud_ms = 0;
};

/// Inputs skipped or degraded, counted since construction (bad input never throws inside a frame).
struct SensorCounters {
  long frames = 0;
  long bad_heatmaps = 0;      ///< inconsistent JointHeatmaps skipped
  long bad_depth = 0;         ///< depth of the wrong size or malformed: ignored for that frame
  long invalid_depth_px = 0;  ///< non-finite / zero / out-of-range depth pixels skipped by the cloud
  long bad_logits = 0;        ///< malformed segmentation: no cloud that frame
  long feedback_used = 0;     ///< frames that fused feedback
  long feedback_stale = 0;    ///< frames whose stored feedback was outside the delay window
  long readded = 0;           ///< fully occluded persons re-added from feedback
};

struct SensorOutput {
  PoseView poses;                      ///< every frame (Pose25DList)
  std::optional<SemanticCloud> cloud;  ///< when one was due (sensor frame, metres)
  SensorTimings timings;
};

/// The networks a node runs on real images; any may be null for process(HeatmapFrame) use.
struct SensorModels {
  std::unique_ptr<PersonDetector> detector;
  std::unique_ptr<PoseEstimator> pose;
  std::unique_ptr<Segmenter> segmenter;
  SensorModels();
  ~SensorModels();
  SensorModels(SensorModels&&) noexcept;
  SensorModels& operator=(SensorModels&&) noexcept;
};

class SensorNode {
 public:
  /// camera: this sensor's intrinsics and extrinsics (from the rig; extrinsics give the ground plane).
  SensorNode(Camera camera, const SensorNodeOptions& options, SensorModels models = {});
  ~SensorNode();
  SensorNode(SensorNode&&) noexcept;
  SensorNode& operator=(SensorNode&&) noexcept;

  /// The CNN path. Throws std::logic_error when a needed model is missing.
  SensorOutput process(const SensorFrame& frame);
  /// From the heatmap stage on: decoding, feedback fusion, 2.5D, semantic cloud (when logits given).
  SensorOutput process(const HeatmapFrame& frame);
  /// The backend's feedback for this sensor; used by the frames that follow. `received` is this
  /// sensor's clock when it arrived: the round-trip delay is received − feedback.sensor_stamp.
  void apply(const Feedback& feedback, Stamp received);

  /// A new sensor pose (a moving sensor, or extrinsics calibrated after start-up): the ground plane of
  /// the following clouds and the default composite segmenter use it.
  void set_T_world_camera(const Eigen::Isometry3d& T_world_camera);
  const Camera& camera() const;
  /// Last measured feedback round-trip delay (s), −1 before any feedback.
  double feedback_delay() const;
  const SensorCounters& counters() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace edgescene::sensor
