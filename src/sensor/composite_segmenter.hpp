#pragma once
// The default Segmenter, built from what this repository really has instead of the paper's
// DeepLab-ADE20K network (docs/sensor.md, "Departures"): floor / wall / ceiling from the depth image's
// geometry and the sensor's extrinsics (height above the floor, surface normal), persons and objects
// from the detector's boxes. Output: 16-class logits on a coarse grid (every `stride` pixels) that the
// semantic cloud samples bilinearly.
#include <Eigen/Geometry>

#include "sensor/segmenter.hpp"

namespace edgescene::sensor {

struct CompositeSegmenterOptions {
  int stride = 4;       ///< logits grid = image / 4 (bilinear sampling in the cloud; measured: no quality loss vs 2)
  int normal_step = 3;  ///< depth px to each side for the central-difference normal (measured on Kinect noise)
  double floor_band = 0.08;            ///< m; |height| below this with an upward normal is floor (rgbd_labels: 8 cm)
  double floor_normal_cos = 0.9;       ///< n·up above this counts as horizontal (about 25°; rgbd_labels)
  double floor_band_no_normal = 0.04;  ///< m; without a usable normal, only this close to the floor
  double ceiling_min_height = 1.9;     ///< m; downward-facing surfaces above this are ceiling (typical rooms 2.4–3 m)
  double wall_normal_cos = 0.25;       ///< |n·up| below this is a vertical surface …
  double wall_min_height = 0.5;  ///< … and above 0.5 m it is wall (furniture sides are lower; measured on ICL-NUIM)
  float strong = 16;             ///< logit of a confident cue: p ≈ 0.78 after the chain's T = 0.25 softmax
  float weak = 6;                ///< a weaker cue (wall, box interior): p ≈ 0.23
  double box_score_min = 0.3;    ///< detections below this score are ignored
};

class CompositeSegmenter final : public Segmenter {
 public:
  /// K: colour-image pinhole; T_world_camera: world z up, the floor at world z = floor_z.
  CompositeSegmenter(const Eigen::Matrix3d& K, const Eigen::Isometry3d& T_world_camera, double floor_z = 0,
                     CompositeSegmenterOptions options = {});
  /// Logits covering frame.rgb (or frame.depth when there is no RGB image). Depth may be at a
  /// different resolution than colour (same field of view). Without depth only boxes contribute.
  ClassLogits segment(const SensorFrame& frame, const Detections& detections) override;
  void set_T_world_camera(const Eigen::Isometry3d& T) { T_world_camera_ = T; }
  const CompositeSegmenterOptions& options() const { return options_; }

 private:
  Eigen::Matrix3d K_;
  Eigen::Isometry3d T_world_camera_;
  double floor_z_;
  CompositeSegmenterOptions options_;
};

}  // namespace edgescene::sensor
