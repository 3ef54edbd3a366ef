#pragma once
// The closed loop in one process (paper Table 1 in simulation): the virtual sensor network's frames
// go through the real sensor code (sensor::SensorNode::process(HeatmapFrame)) into the real backend
// (BackendNode); the backend's feedback returns to each SensorNode after a simulated pipeline delay
// (SensorNode::apply). Several configurations ("rows") run in lock step on the very same simulated
// frames — the perception model never knows which row it serves — so their differences are paired.
//
// Deterministic and single-threaded: the same options give the same numbers bit for bit (only the
// measured timings differ).
#include <array>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "backend/backend_node.hpp"
#include "eval/metrics/map_accuracy.hpp"
#include "eval/metrics/reprojection.hpp"
#include "sensor/sensor_node_options.hpp"
#include "sim/virtual_network.hpp"

namespace edgescene::sim {

/// One configuration of the loop (paper Table 1 rows).
struct LoopRow {
  std::string name;
  bool feedback = true;         ///< sensors fuse the backend's feedback (RSS 2021 semantic feedback)
  bool occlusion_flags = true;  ///< feedback joints carry the map's occlusion flags (paper §3.4)
  bool use_depth = true;        ///< association uses the RGB-D keypoint depth (paper §3.4)
};

/// no_feedback, feedback, feedback_occlusion, feedback_occlusion_depth.
std::vector<LoopRow> table1_rows();

/// One true person in one fused frame (`eval table1 --person-trace`).
struct PersonTrace {
  int gt_id = -1;
  int fused_id = -1;       ///< matched fused track, −1 = unmatched
  double mean_err_m = -1;  ///< mean COCO-17 joint error of the match (−1 = unmatched)
  int worst_joint = -1;    ///< COCO index of the largest joint error
  double worst_err_m = 0;
  int activity = 0;                                   ///< sim::Activity as int
  double nearest_m = 0;                               ///< ground-plane distance to the nearest other true person
  Eigen::Vector3d mid_hip = Eigen::Vector3d::Zero();  ///< the true mid-hip (world, m)
  Eigen::Vector3d mid_hip_error =
      Eigen::Vector3d::Zero();  ///< fused − true mid-hip of the match (0 = unmatched or invalid)
  int views = 0;                ///< cameras that formed the matched estimate
};

/// One fused frame of one row, for diagnosing the metrics over time (`eval table1 --trace`).
struct FrameTrace {
  int row = 0;                   ///< index into ClosedLoopOptions::rows
  int frame = 0;                 ///< frame index of the fused stamp
  double t = 0;                  ///< s since the start
  double min_gt_distance_m = 0;  ///< smallest ground-plane distance between two true persons' mid-hips
  int gt = 0, pred = 0, matched = 0;
  int duplicates = 0;    ///< pairs of fused persons whose mid-hips are < 0.3 m apart (one person tracked twice)
  double err_sum_m = 0;  ///< Σ joint errors of the matched persons (COCO-17)
  int joints = 0;
  int switches = 0;                  ///< true persons whose matched fused id changed at this frame
  int switches_to_new_id = 0;        ///< … to a fused id never seen before (a track birth)
  double switch_min_distance_m = 0;  ///< for a switch: that person's distance to its nearest other true person
  std::vector<PersonTrace> persons;  ///< one per true person
};

struct ClosedLoopOptions {
  int frames = 1000;  ///< Table 1 is scored over ≥ 1000 frames
  double feedback_delay_s =
      0.1;  ///< backend → sensor pipeline delay (predictor default, docs/reference/original-system.md §4.2)
  std::vector<LoopRow> rows = table1_rows();
  sensor::SensorNodeOptions sensor;                        ///< use_feedback is set per row
  BackendNodeOptions backend;                              ///< occlusion_flags and association.use_depth set per row
  eval::ReprojectionOptions reprojection{50, 0, 3, true};  ///< occluded (feedback-replaced) joints are no detections
  double match_gate_m = 0.5;  ///< fused ↔ true person match for MPJPE (as the ID-switch metric)
  double surface_tolerance =
      0.15;  ///< m; voxel ↔ scene surface for map accuracy (half diagonal of a 10 cm voxel + noise)
  std::function<void(int done, int total)> progress;  ///< called after every frame (apps print it)
  std::function<void(const FrameTrace&)> trace;       ///< called per row and fused frame when set
};

struct ComponentTimes {
  double sim_ms = 0;       ///< rendering + perception model, all cameras (shared by the rows)
  double sensor_ms = 0;    ///< SensorNode::process, all cameras
  double pose_ms = 0;      ///< backend pose pipeline
  double map_ms = 0;       ///< cloud integration into the map
  double feedback_ms = 0;  ///< SensorNode::apply, all cameras
};

struct RowResult {
  LoopRow row;
  eval::ReprojectionStats reprojection;
  double mpjpe_mm = 0;  ///< COCO-17 joints of matched fused persons vs truth
  long mpjpe_joints = 0;
  double recall = 0;  ///< share of true person instances matched by a fused person
  int id_switches = 0;
  eval::MapAccuracy map;
  int results = 0;  ///< fused frame sets
  long readded = 0, feedback_used = 0, occluded_joints_reported = 0;
  ComponentTimes ms_per_frame;
  /// Map updates (1 Hz outputs) after the move until no voxel of the moved object's class stays in its
  /// old place (−1: never within the run, or no move in the run). Counted from the first output that
  /// holds a cloud captured after the move; outputs before it cannot show the move.
  int moved_object_updates_to_clear = -1;
  std::vector<long> moved_object_residual;  ///< voxels of its class left in the old place, per update after the move
  long moved_object_voxels_before = -1;     ///< the same count in the last output before the move was seen
  std::array<double, 8> mpjpe_class_mm{};   ///< MPJPE per JointClass (kOther unused: COCO-17 only)
  double median_joint_error_mm = 0;         ///< median over all matched joints
  double joints_over_100mm = 0;             ///< share of matched joints more than 10 cm off
  double mpjpe_measured_mm = 0;             ///< MPJPE over joints measured in the frame (not carried from the track)
  double carried_share = 0;                 ///< share of matched joints carried from the track's prediction
  double mpjpe_seated_mm = 0;               ///< MPJPE of persons sitting down, seated or getting up
  double mpjpe_not_seated_mm = 0;           ///< … of everyone else
  double seated_share = 0;                  ///< share of matched joints from seated persons
};

struct ClosedLoopResult {
  std::vector<RowResult> rows;
  int frames = 0;
  double sim_ms_per_frame = 0;
  std::string moved_object;  ///< the first move of the scene within the run, if any
};

/// The prior map of the scene's empty building (sim/hall_scene.hpp prior_points → map::add_prior).
map::VoxelMap make_prior_map(const HallScene& scene, const map::VoxelMapOptions& options = {});

/// Runs every row for options.frames frames of `network` (which is advanced).
ClosedLoopResult run_closed_loop(VirtualSensorNetwork& network, const ClosedLoopOptions& options = {});

}  // namespace edgescene::sim
