#pragma once
// Every tunable of a SensorNode, grouped by the stage that uses it.
#include <optional>

#include "sensor/cloud/semantic_cloud_builder.hpp"
#include "sensor/composite_segmenter.hpp"
#include "sensor/feedback_fusion.hpp"
#include "sensor/heatmap_decoder.hpp"
#include "sensor/human_tracking.hpp"
#include "sensor/keypoint_depth.hpp"
#include "sensor/thermal_detector.hpp"

namespace edgescene::sensor {

struct SensorNodeOptions {
  double detector_period =
      1.0;  ///< s; the detector reruns after delta_t_det (docs/reference/original-system.md §3.1 launch value)
  double cloud_period = 1.0;  ///< s; segmentation + semantic cloud at ~1 Hz (docs/reference/original-system.md §3.8)
  int top_k = 15;  ///< persons and objects kept per detector frame (docs/reference/original-system.md §3.1 launch)
  HeatmapDecoderOptions decoder;
  HumanTrackingOptions tracking;
  bool use_feedback = true;  ///< feedback_type "skel" (docs/reference/original-system.md §3.1)
  FeedbackFusionOptions feedback;
  KeypointDepthOptions depth;
  SemanticCloudOptions cloud;
  /// Ground plane from the camera's extrinsics (world z = floor_z); false: RANSAC on the cloud.
  bool ground_from_extrinsics = true;
  double floor_z = 0;  ///< m; the world floor height (original: z = 0 of `base`)
  /// No segmenter in SensorModels: use a CompositeSegmenter built from the camera's intrinsics and
  /// extrinsics (only with ground_from_extrinsics; the paper's DeepLab is not available, docs/sensor.md).
  bool default_segmenter = true;
  CompositeSegmenterOptions composite;
  /// The thermal camera, when the sensor has one; its person boxes join the RGB ones.
  std::optional<ThermalCamera> thermal;
  ThermalDetectorOptions thermal_detector;
  ThermalProjectionOptions thermal_projection;
  double thermal_max_iou = 0.1;  ///< a thermal box is added when its IoU with every RGB person box is below
                                 ///< (docs/reference/original-system.md §3.2)
};

}  // namespace edgescene::sensor
