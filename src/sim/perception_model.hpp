#pragma once
// The perception model of a virtual smart edge sensor: what its CNNs would output, driven by ground
// truth. It produces the sensor's network outputs at the heatmap stage (sensor/sensor_frame.hpp
// HeatmapFrame): person crops with per-joint heatmaps, object detections, segmentation logits. The
// rest of the sensor path (decoding, feedback fusion, 2.5D, semantic cloud) is the real SensorNode.
//
// Joints OCCLUDED in a view (by furniture or another person; self-occlusion is left to the network's
// pose prior) do not get clean noise: their estimate collapses toward the visible side — the
// mirror joint when that is visible, else the nearest visible joint — with moderate confidence
// (paper §4.3, Fig. 6 (b): "heavy occlusion causes the pose estimation to collapse to the visible
// side only"). The model never sees feedback: it depends only on the truth, the camera and its seed.
#include <array>
#include <random>
#include <vector>

#include "core/camera.hpp"
#include "sensor/class_logits.hpp"
#include "sensor/detection.hpp"
#include "sensor/joint_heatmaps.hpp"
#include "sim/camera_render.hpp"  // LabelImage

namespace edgescene::sim {

struct PerceptionOptions {
  // ---- person detector / crops (CenterNet ~1 Hz with keypoint-tracked crops between,
  // docs/reference/original-system.md §3.2–3.3)
  double min_visible_fraction = 0.15;   ///< fewer of the 17 joints visible: never cropped (assumed)
  double full_visible_fraction = 0.45;  ///< from here on the detection probability is 1 − miss (assumed)
  double miss_probability = 0.02;     ///< per person and frame when well visible (assumed; tracked crops bridge misses)
  double min_box_height_px = 20;      ///< smaller persons are not found (CenterNet's smallest objects, assumed)
  double box_margin = 0.08;           ///< joint extent enlarged by this share of its height (head top, feet)
  double box_jitter = 0.03;           ///< σ of every box edge, as a share of the box height (assumed)
  double false_positive_rate = 0.01;  ///< expected false person crops per view and frame (Poisson, assumed)
  int grid = 48;                      ///< heatmap grid (JointHeatmaps: MoveNet Lightning 48 × 48)
  double crop_scale = 1.25;  ///< square crop = 1.25 × the box's longer side (docs/reference/original-system.md §3.3)
  // ---- visible joints
  double rel_sigma = 0.01;            ///< localisation σ = 1 % of the person's pixel height (top-down nets, assumed)
  double sigma_px_per_m = 0.15;       ///< + 0.15 px per metre of distance (less detail far away, assumed)
  double min_blob_sigma_cells = 1.0;  ///< heatmap peaks are never narrower than one cell (MoveNet-like)
  double conf_near = 0.9;             ///< peak amplitude (= confidence) at ≤ near_m
  double conf_far = 0.55;             ///< … falling linearly to this at ≥ far_m (assumed)
  double near_m = 3, far_m = 15;
  double conf_jitter = 0.08;             ///< uniform ± on the amplitude
  double joint_miss_probability = 0.03;  ///< a visible joint whose peak stays below the 0.3 threshold (assumed)
  double swap_probability = 0.01;        ///< a whole person's left and right swapped (assumed)
  // ---- occluded joints: the collapse failure
  double collapse_min = 0.5;           ///< the estimate moves this share …
  double collapse_max = 1.0;           ///< … up to all the way toward the visible anchor (paper Fig. 6 (b))
  double occluded_conf_min = 0.35;     ///< moderate confidence: above the 0.3 part threshold …
  double occluded_conf_max = 0.6;      ///< … below a clearly visible joint's
  double occluded_sigma_factor = 1.5;  ///< their peaks are wider
  // ---- object detections (for the semantic cloud's box fusion)
  double object_score_min = 0.5, object_score_max = 0.9;  ///< CenterNet scores of furniture (assumed)
  // ---- segmentation (DeepLab, ~1 Hz, docs/reference/original-system.md §3.8)
  int logits_downsample = 1;                 ///< logits grid = label image (the depth resolution, colour / 2) / this
  double logit_margin = 10;                  ///< true-class logit above the others (confident pixels, assumed)
  double logit_margin_sigma = 2;             ///< its spread per cell
  double logit_noise = 1;                    ///< σ of every class logit
  int boundary_px = 6;                       ///< within this many image px of another class …
  double boundary_error_probability = 0.35;  ///< … a cell takes the neighbour's class (bleeding at edges, assumed)
};

enum class JointVisibility : std::uint8_t { kVisible, kOccluded, kOutside };

/// Ground truth of one person in one camera view.
struct PersonInView {
  int person = -1;
  std::array<Eigen::Vector2d, sensor::kCocoJoints> px{};  ///< projected joints (distortion applied)
  std::array<double, sensor::kCocoJoints> depth{};        ///< camera z (m); ≤ 0 = behind
  std::array<JointVisibility, sensor::kCocoJoints> vis{};
  double distance = 0;  ///< m, camera centre to mid-hip
  double visible_fraction() const;
};

struct PersonCrops {
  std::vector<sensor::JointHeatmaps> crops;
  std::vector<int> labels;  ///< true person per crop, −1 = false positive
};

/// Person crops of one view (one per detected true person, plus false positives).
PersonCrops perceive_persons(const Camera& camera, const std::vector<PersonInView>& truth, const PerceptionOptions& o,
                             std::mt19937_64& rng);

/// One joint's heatmap: a Gaussian of σ (image px) and amplitude `amp` at image pixel `px`, written
/// (max) into joint k's channel within 3σ.
void draw_joint(sensor::JointHeatmaps& h, int k, const Eigen::Vector2d& px, double sigma_px, double amp);
/// Square crop around a box (crop_scale × longer side) and its grid_to_image.
void set_crop(sensor::JointHeatmaps& h, const Eigen::Vector4d& box, const PerceptionOptions& o);

/// Segmentation logits (num_classes planes on the downsampled grid) from per-pixel ground truth.
sensor::ClassLogits segmentation_logits(const LabelImage& labels, int num_classes, const PerceptionOptions& o,
                                        std::mt19937_64& rng);

}  // namespace edgescene::sim
