#include "sim/closed_loop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <map>

#include "backend/map/map_output.hpp"
#include "backend/map/prior_map.hpp"
#include "core/hungarian.hpp"
#include "eval/metrics/id_switches.hpp"
#include "sensor/sensor_node.hpp"

namespace edgescene::sim {

namespace {

using clock_type = std::chrono::steady_clock;
double ms_since(clock_type::time_point t0) {
  return std::chrono::duration<double, std::milli>(clock_type::now() - t0).count();
}

bool inside(const std::vector<Box>& boxes, const Eigen::Vector3d& p, double margin) {
  return std::any_of(boxes.begin(), boxes.end(), [&](const Box& b) {
    return (p.array() >= b.min.array() - margin).all() && (p.array() <= b.max.array() + margin).all();
  });
}

struct PendingFeedback {
  int due_frame = 0;
  int camera = 0;
  Feedback feedback;
};

struct RowState {
  RowResult result;
  std::vector<sensor::SensorNode> nodes;
  std::unique_ptr<BackendNode> backend;
  std::deque<PendingFeedback> pending;
  std::map<int, std::vector<PoseView>> views;  ///< sensor outputs of the recent frames
  double err_sum = 0;
  long gt_instances = 0, matched = 0;
  std::vector<eval::IdFrame> id_frames;
  ComponentTimes sum;
  std::array<double, 8> class_sum{};
  std::array<long, 8> class_n{};
  std::vector<float> joint_errors;
  double measured_sum = 0;
  long measured_n = 0, carried_n = 0;
  double seated_sum = 0, other_sum = 0;
  long seated_n = 0, other_n = 0;
  int updates_after_move = 0;
  bool move_observed = false;  ///< a cloud captured at or after the move has been integrated
  bool cleared = false;
  int index = 0;
  std::map<int, int> last_pid;  ///< true person → fused id at its last match (for the trace)
  std::vector<int> seen_pids;
};

}  // namespace

std::vector<LoopRow> table1_rows() {
  return {{"no_feedback", false, false, false},
          {"feedback", true, false, false},
          {"feedback_occlusion", true, true, false},
          {"feedback_occlusion_depth", true, true, true}};
}

map::VoxelMap make_prior_map(const HallScene& scene, const map::VoxelMapOptions& options) {
  map::VoxelMap m(options);
  std::vector<Eigen::Vector3f> pts;
  std::vector<int> labels;
  prior_points(scene, pts, labels);
  map::add_prior(m, pts, labels);
  return m;
}

namespace {

/// The first move of an object within the run: its old and new place, for the disappearance check.
struct MoveCheck {
  const ObjectMove* move = nullptr;
  std::vector<Box> old_place, new_place;
  int moved_class = -1;
};

MoveCheck find_first_move(const HallScene& scene, int first_frame, int frames, double frame_rate) {
  MoveCheck check;
  for (const auto& m : scene.moves)
    if (m.at_s >= first_frame / frame_rate && m.at_s < (first_frame + frames) / frame_rate &&
        (!check.move || m.at_s < check.move->at_s))
      check.move = &m;
  if (check.move) {
    check.old_place = scene.object_boxes(check.move->object, check.move->at_s - 1e-6);
    check.new_place = scene.object_boxes(check.move->object, check.move->at_s + 1e-6);
    if (!check.old_place.empty()) check.moved_class = check.old_place[0].cls;
  }
  return check;
}

/// Per true person, the distance (m, ground plane) of the closest other true person's mid-hip.
std::vector<double> nearest_other_person(const std::vector<eval::IdPose>& truth) {
  std::vector<double> nearest(truth.size(), 1e9);
  for (std::size_t g = 0; g < truth.size(); ++g)
    for (std::size_t h = 0; h < truth.size(); ++h)
      if (g != h)
        nearest[g] = std::min(nearest[g],
                              (truth[g].joints.col(kMidHip).head<2>() - truth[h].joints.col(kMidHip).head<2>()).norm());
  return nearest;
}

/// The four rows of Table 1 run side by side on the same simulated frames: every row has its own
/// sensors and backend, fed the same frame, scored against the same truth.
class ClosedLoopRun {
 public:
  ClosedLoopRun(VirtualSensorNetwork& network, const ClosedLoopOptions& options)
      : network_(network),
        rig_(network.rig()),
        scene_(network.scene()),
        frame_rate_(network.options().frame_rate),
        start_stamp_(network.options().start_stamp),
        options_(options),
        delay_frames_(std::max(1, static_cast<int>(std::lround(options.feedback_delay_s * frame_rate_)))),
        prior_(make_prior_map(scene_, options.backend.map)),
        period_ns_(1e9 / frame_rate_),
        move_(find_first_move(scene_, network.next_index(), options.frames, frame_rate_)) {}

  ClosedLoopResult run() {
    ClosedLoopResult result;
    if (move_.move) result.moved_object = move_.move->object;
    make_rows();
    double sim_ms = 0;
    for (int n = 0; n < options_.frames; ++n) {
      const auto t0 = clock_type::now();
      const SimFrame frame = network_.step();
      sim_ms += ms_since(t0);
      for (RowState& row : rows_) step_row(row, frame);
      if (options_.progress) options_.progress(n + 1, options_.frames);
    }
    const double t_end = to_seconds(network_.stamp_of(network_.next_index() - 1) - start_stamp_);
    for (RowState& row : rows_) result.rows.push_back(finish_row(row, sim_ms, t_end));
    result.frames = options_.frames;
    result.sim_ms_per_frame = sim_ms / std::max(1, options_.frames);
    return result;
  }

 private:
  VirtualSensorNetwork& network_;
  const Rig& rig_;
  const HallScene& scene_;
  const double frame_rate_;
  const Stamp start_stamp_;
  const ClosedLoopOptions& options_;
  const int delay_frames_;
  const map::VoxelMap prior_;
  const double period_ns_;
  const MoveCheck move_;
  std::vector<RowState> rows_;

  void make_rows() {
    rows_.resize(options_.rows.size());
    for (std::size_t r = 0; r < rows_.size(); ++r) {
      RowState& row = rows_[r];
      row.result.row = options_.rows[r];
      row.index = static_cast<int>(r);
      sensor::SensorNodeOptions sensor_options = options_.sensor;
      sensor_options.use_feedback = options_.rows[r].feedback;
      for (const Camera& cam : rig_.cameras) row.nodes.emplace_back(cam, sensor_options);
      BackendNodeOptions backend_options = options_.backend;
      backend_options.occlusion_flags = options_.rows[r].occlusion_flags;
      backend_options.pose.association.use_depth = options_.rows[r].use_depth;
      row.backend = std::make_unique<BackendNode>(rig_, backend_options, &prior_);
    }
  }

  void step_row(RowState& row, const SimFrame& frame) {
    apply_due_feedback(row, frame);
    run_sensors_and_backend(row, frame);
    row.views.erase(row.views.begin(), row.views.lower_bound(frame.index - 15));
    check_moved_object(row, frame);
  }

  /// Feedback that has arrived by this frame, applied to its sensors.
  void apply_due_feedback(RowState& row, const SimFrame& frame) {
    const auto t0 = clock_type::now();
    while (!row.pending.empty() && row.pending.front().due_frame <= frame.index) {
      const PendingFeedback& p = row.pending.front();
      row.nodes[p.camera].apply(p.feedback, frame.views[p.camera].frame.stamp);
      row.pending.pop_front();
    }
    row.sum.feedback_ms += ms_since(t0);
  }

  /// Every camera's frame through its SensorNode, the outputs into the row's backend.
  void run_sensors_and_backend(RowState& row, const SimFrame& frame) {
    const int k = frame.index;
    auto& views = row.views[k];
    views.resize(rig_.size());
    for (std::size_t c = 0; c < rig_.size(); ++c) {
      const auto t0 = clock_type::now();
      sensor::SensorOutput output = row.nodes[c].process(frame.views[c].frame);
      row.sum.sensor_ms += ms_since(t0);
      for (const auto& p : output.poses.persons)
        for (const auto& kp : p.keypoints) row.result.occluded_joints_reported += kp.occluded;
      views[c] = output.poses;
      if (auto fused = row.backend->push(output.poses)) {
        handle_result(row, *fused, k);
        row.sum.pose_ms +=
            row.backend->refresh_occlusion();  // 0 unless pose.deferred_occlusion (the live backend's place)
      }
      if (output.cloud) {
        row.sum.map_ms += row.backend->push(*output.cloud).ms;
        row.move_observed |= move_.move && frame.time_s >= move_.move->at_s;
      }
    }
  }

  // The moved object: map outputs after the move until its old place holds none of its class. An
  // output made before any cloud of the moved scene reached the map cannot show the move (with the
  // 1 Hz output in phase with the move at t = 10 s, one is published at the very frame of the move),
  // so the count starts with the first output that holds such a cloud.
  void check_moved_object(RowState& row, const SimFrame& frame) {
    auto update = row.backend->map_update(frame.stamp);
    if (!update || !move_.move || row.cleared) return;
    long residual = 0;
    for (const auto& v : update->voxels) {
      const Eigen::Vector3d p = v.position.cast<double>();
      residual += v.cls == move_.moved_class && inside(move_.old_place, p, 0.05) && !inside(move_.new_place, p, 0.05);
    }
    if (!row.move_observed) {
      row.result.moved_object_voxels_before = residual;
      return;
    }
    ++row.updates_after_move;
    row.result.moved_object_residual.push_back(residual);
    if (residual == 0) {
      row.cleared = true;
      row.result.moved_object_updates_to_clear = row.updates_after_move;
    }
  }

  /// One fused frame set: its feedback queued for the sensors, scored against the truth at its stamp.
  void handle_result(RowState& row, const pose3d::PoseFrameResult& fused, int now) {
    ++row.result.results;
    row.sum.pose_ms += fused.timings.total_ms();
    const int j = static_cast<int>(std::lround((fused.stamp - start_stamp_) / period_ns_));
    // Feedback back to the sensors after the pipeline delay.
    if (row.result.row.feedback)
      for (const Feedback& fb : fused.feedback) {
        const int c = rig_.index_of(fb.camera_id);
        if (c >= 0) row.pending.push_back({now + delay_frames_, c, fb});
      }
    const auto it = row.views.find(j);
    if (it == row.views.end()) return;
    row.result.reprojection.add(eval::reprojection_error(rig_, it->second, fused.fused.persons, options_.reprojection));
    // Ground truth at the fused stamp; MPJPE over matched persons, ID switches.
    const double t = to_seconds(fused.stamp - start_stamp_);
    eval::IdFrame id_frame;
    for (int i = 0; i < network_.people().size(); ++i)
      id_frame.gt.push_back(eval::id_pose(network_.people().pose(i, t)));
    for (const Person3D& p : fused.fused.persons) id_frame.pred.push_back(eval::id_pose(p));
    const std::vector<double> nearest = nearest_other_person(id_frame.gt);
    FrameTrace trace = start_trace(row, fused, id_frame, nearest, j, t);
    if (!id_frame.pred.empty() && !id_frame.gt.empty()) score_matches(row, fused, id_frame, nearest, t, trace);
    row.gt_instances += static_cast<long>(id_frame.gt.size());
    if (options_.trace) options_.trace(trace);
    row.id_frames.push_back(std::move(id_frame));
  }

  /// The frame's trace before matching: counts, the closest true persons, duplicate fused persons.
  FrameTrace start_trace(const RowState& row, const pose3d::PoseFrameResult& fused, const eval::IdFrame& id_frame,
                         const std::vector<double>& nearest, int frame, double t) const {
    FrameTrace trace;
    trace.row = row.index;
    trace.frame = frame;
    trace.t = t;
    trace.gt = static_cast<int>(id_frame.gt.size());
    trace.pred = static_cast<int>(id_frame.pred.size());
    trace.min_gt_distance_m = nearest.empty() ? 1e9 : *std::min_element(nearest.begin(), nearest.end());
    trace.switch_min_distance_m = 1e9;
    const auto& persons = fused.fused.persons;
    for (std::size_t p = 0; p < persons.size(); ++p)
      for (std::size_t q = p + 1; q < persons.size(); ++q) {
        const auto& a = persons[p].joints[kMidHip];
        const auto& b = persons[q].joints[kMidHip];
        trace.duplicates += a.valid() && b.valid() && (a.pos - b.pos).head<2>().norm() < 0.3;
      }
    trace.persons.resize(id_frame.gt.size());
    for (std::size_t g = 0; g < id_frame.gt.size(); ++g) {
      trace.persons[g].gt_id = id_frame.gt[g].id;
      trace.persons[g].nearest_m = nearest[g];
      trace.persons[g].mid_hip = id_frame.gt[g].joints.col(kMidHip);
      trace.persons[g].activity = static_cast<int>(network_.people().activity(static_cast<int>(g), t));
    }
    return trace;
  }

  /// True and fused persons matched by mean joint error (gated); ID switches and joint errors of the matches.
  void score_matches(RowState& row, const pose3d::PoseFrameResult& fused, const eval::IdFrame& id_frame,
                     const std::vector<double>& nearest, double t, FrameTrace& trace) {
    Eigen::MatrixXd cost(id_frame.gt.size(), id_frame.pred.size());
    for (std::size_t g = 0; g < id_frame.gt.size(); ++g)
      for (std::size_t p = 0; p < id_frame.pred.size(); ++p)
        cost(g, p) = std::min(1e6, eval::mean_joint_error(id_frame.gt[g], id_frame.pred[p]));
    const auto assignment = solve_assignment(cost, options_.match_gate_m);
    for (std::size_t g = 0; g < assignment.size(); ++g) {
      if (assignment[g] < 0) continue;
      ++row.matched;
      const Person3D& person = fused.fused.persons[assignment[g]];
      ++trace.matched;
      const bool is_new = std::find(row.seen_pids.begin(), row.seen_pids.end(), person.id) == row.seen_pids.end();
      if (is_new) row.seen_pids.push_back(person.id);
      const auto last = row.last_pid.find(id_frame.gt[g].id);
      if (last != row.last_pid.end() && last->second != person.id) {
        ++trace.switches;
        trace.switches_to_new_id += is_new;
        trace.switch_min_distance_m = std::min(trace.switch_min_distance_m, nearest[g]);
      }
      row.last_pid[id_frame.gt[g].id] = person.id;
      const Activity act = network_.people().activity(static_cast<int>(g), t);
      const bool seated = act == Activity::kSitDown || act == Activity::kSit || act == Activity::kStandUp;
      PersonTrace& person_trace = trace.persons[g];
      person_trace.fused_id = person.id;
      person_trace.mean_err_m = cost(static_cast<Eigen::Index>(g), assignment[g]);
      person_trace.views = person.views;
      if (person.joints[kMidHip].valid())
        person_trace.mid_hip_error = person.joints[kMidHip].pos - person_trace.mid_hip;
      add_joint_errors(row, person, id_frame.gt[g], seated, trace, person_trace);
    }
  }

  /// The matched person's per-joint errors into the row's sums (per class, seated or not, measured or carried).
  static void add_joint_errors(RowState& row, const Person3D& person, const eval::IdPose& truth, bool seated,
                               FrameTrace& trace, PersonTrace& person_trace) {
    for (int k = 0; k < kNumCocoJoints; ++k) {
      if (!person.joints[k].valid()) continue;
      const double e = (person.joints[k].pos - truth.joints.col(k)).norm();
      if (e > person_trace.worst_err_m) person_trace.worst_err_m = e, person_trace.worst_joint = k;
      row.err_sum += e;
      trace.err_sum_m += e;
      ++trace.joints;
      ++row.result.mpjpe_joints;
      const int jc = static_cast<int>(joint_class(k));
      row.class_sum[jc] += e;
      ++row.class_n[jc];
      row.joint_errors.push_back(static_cast<float>(e));
      if (seated)
        row.seated_sum += e, ++row.seated_n;
      else
        row.other_sum += e, ++row.other_n;
      if (person.joints[k].carried)
        ++row.carried_n;
      else
        row.measured_sum += e, ++row.measured_n;
    }
  }

  /// The row's figures from its sums, its sensors' counters and its final map.
  RowResult finish_row(RowState& row, double sim_ms, double t_end) const {
    RowResult& r = row.result;
    r.mpjpe_mm = r.mpjpe_joints ? 1000.0 * row.err_sum / r.mpjpe_joints : 0.0;
    for (int c = 0; c < 8; ++c) r.mpjpe_class_mm[c] = row.class_n[c] ? 1000.0 * row.class_sum[c] / row.class_n[c] : 0.0;
    if (!row.joint_errors.empty()) {
      auto mid = row.joint_errors.begin() + row.joint_errors.size() / 2;
      std::nth_element(row.joint_errors.begin(), mid, row.joint_errors.end());
      r.median_joint_error_mm = 1000.0 * *mid;
      r.joints_over_100mm = static_cast<double>(std::count_if(row.joint_errors.begin(), row.joint_errors.end(),
                                                              [](float e) { return e > 0.1f; })) /
                            row.joint_errors.size();
    }
    r.mpjpe_seated_mm = row.seated_n ? 1000.0 * row.seated_sum / row.seated_n : 0.0;
    r.mpjpe_not_seated_mm = row.other_n ? 1000.0 * row.other_sum / row.other_n : 0.0;
    r.seated_share = r.mpjpe_joints ? static_cast<double>(row.seated_n) / r.mpjpe_joints : 0.0;
    r.mpjpe_measured_mm = row.measured_n ? 1000.0 * row.measured_sum / row.measured_n : 0.0;
    r.carried_share = r.mpjpe_joints ? static_cast<double>(row.carried_n) / r.mpjpe_joints : 0.0;
    r.recall = row.gt_instances ? static_cast<double>(row.matched) / row.gt_instances : 0.0;
    r.id_switches = eval::count_id_switches(row.id_frames).switches;
    for (const auto& node : row.nodes) {
      r.readded += node.counters().readded;
      r.feedback_used += node.counters().feedback_used;
    }
    std::vector<eval::LabelledVoxel> voxels;
    for (const auto& v : map::occupied_voxels(row.backend->map()))
      voxels.push_back({v.position.cast<double>(), v.cls, v.prior});
    r.map = eval::map_class_accuracy(voxels, [&](const Eigen::Vector3d& p) {
      std::vector<int> c;
      surface_class_near(scene_, p, t_end, options_.surface_tolerance, &c);
      return c;
    });
    const double nf = std::max(1, options_.frames);
    r.ms_per_frame = {sim_ms / nf, row.sum.sensor_ms / nf, row.sum.pose_ms / nf, row.sum.map_ms / nf,
                      row.sum.feedback_ms / nf};
    return r;
  }
};

}  // namespace

ClosedLoopResult run_closed_loop(VirtualSensorNetwork& network, const ClosedLoopOptions& options) {
  return ClosedLoopRun(network, options).run();
}

}  // namespace edgescene::sim
