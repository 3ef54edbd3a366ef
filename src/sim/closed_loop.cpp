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

ClosedLoopResult run_closed_loop(VirtualSensorNetwork& net, const ClosedLoopOptions& o) {
  const Rig& rig = net.rig();
  const HallScene& scene = net.scene();
  const auto& nopt = net.options();
  const int delay_frames = std::max(1, static_cast<int>(std::lround(o.feedback_delay_s * nopt.frame_rate)));
  const map::VoxelMap prior = make_prior_map(scene, o.backend.map);
  const double period_ns = 1e9 / nopt.frame_rate;
  const int first = net.next_index();

  // The first move of an object within the run: its old and new place, for the disappearance check.
  ClosedLoopResult out;
  const ObjectMove* move = nullptr;
  for (const auto& m : scene.moves)
    if (m.at_s >= first / nopt.frame_rate && m.at_s < (first + o.frames) / nopt.frame_rate && (!move || m.at_s < move->at_s))
      move = &m;
  std::vector<Box> old_place, new_place;
  int moved_class = -1;
  if (move) {
    out.moved_object = move->object;
    old_place = scene.object_boxes(move->object, move->at_s - 1e-6);
    new_place = scene.object_boxes(move->object, move->at_s + 1e-6);
    if (!old_place.empty()) moved_class = old_place[0].cls;
  }

  std::vector<RowState> rows(o.rows.size());
  for (std::size_t r = 0; r < rows.size(); ++r) {
    RowState& s = rows[r];
    s.result.row = o.rows[r];
    s.index = static_cast<int>(r);
    sensor::SensorNodeOptions so = o.sensor;
    so.use_feedback = o.rows[r].feedback;
    for (const Camera& cam : rig.cameras) s.nodes.emplace_back(cam, so);
    BackendNodeOptions bo = o.backend;
    bo.occlusion_flags = o.rows[r].occlusion_flags;
    bo.pose.association.use_depth = o.rows[r].use_depth;
    s.backend = std::make_unique<BackendNode>(rig, bo, &prior);
  }

  auto handle = [&](RowState& s, const pose3d::PoseFrameResult& res, int now) {
    ++s.result.results;
    s.sum.pose_ms += res.timings.total_ms();
    const int j = static_cast<int>(std::lround((res.stamp - nopt.start_stamp) / period_ns));
    // Feedback back to the sensors after the pipeline delay.
    if (s.result.row.feedback)
      for (const Feedback& fb : res.feedback) {
        const int c = rig.index_of(fb.camera_id);
        if (c >= 0) s.pending.push_back({now + delay_frames, c, fb});
      }
    const auto it = s.views.find(j);
    if (it == s.views.end()) return;
    s.result.reprojection.add(eval::reprojection_error(rig, it->second, res.fused.persons, o.reprojection));
    // Ground truth at the fused stamp; MPJPE over matched persons, ID switches.
    const double t = to_seconds(res.stamp - nopt.start_stamp);
    eval::IdFrame idf;
    for (int i = 0; i < net.people().size(); ++i) idf.gt.push_back(eval::id_pose(net.people().pose(i, t)));
    for (const Person3D& p : res.fused.persons) idf.pred.push_back(eval::id_pose(p));
    FrameTrace tr;
    tr.row = s.index;
    tr.frame = j;
    tr.t = t;
    tr.gt = static_cast<int>(idf.gt.size());
    tr.pred = static_cast<int>(idf.pred.size());
    std::vector<double> nearest(idf.gt.size(), 1e9);
    for (std::size_t g = 0; g < idf.gt.size(); ++g)
      for (std::size_t h = 0; h < idf.gt.size(); ++h)
        if (g != h)
          nearest[g] = std::min(nearest[g], (idf.gt[g].joints.col(kMidHip).head<2>() - idf.gt[h].joints.col(kMidHip).head<2>()).norm());
    tr.min_gt_distance_m = nearest.empty() ? 1e9 : *std::min_element(nearest.begin(), nearest.end());
    tr.switch_min_distance_m = 1e9;
    for (std::size_t p = 0; p < res.fused.persons.size(); ++p)
      for (std::size_t q = p + 1; q < res.fused.persons.size(); ++q) {
        const auto& a = res.fused.persons[p].joints[kMidHip];
        const auto& b = res.fused.persons[q].joints[kMidHip];
        tr.duplicates += a.valid() && b.valid() && (a.pos - b.pos).head<2>().norm() < 0.3;
      }
    tr.persons.resize(idf.gt.size());
    for (std::size_t g = 0; g < idf.gt.size(); ++g) {
      tr.persons[g].gt_id = idf.gt[g].id;
      tr.persons[g].nearest_m = nearest[g];
      tr.persons[g].mid_hip = idf.gt[g].joints.col(kMidHip);
      tr.persons[g].activity = static_cast<int>(net.people().activity(static_cast<int>(g), t));
    }
    if (!idf.pred.empty() && !idf.gt.empty()) {
      Eigen::MatrixXd cost(idf.gt.size(), idf.pred.size());
      for (std::size_t g = 0; g < idf.gt.size(); ++g)
        for (std::size_t p = 0; p < idf.pred.size(); ++p)
          cost(g, p) = std::min(1e6, eval::mean_joint_error(idf.gt[g], idf.pred[p]));
      const auto a = solve_assignment(cost, o.match_gate_m);
      for (std::size_t g = 0; g < a.size(); ++g) {
        if (a[g] < 0) continue;
        ++s.matched;
        const Person3D& fused = res.fused.persons[a[g]];
        ++tr.matched;
        const bool is_new = std::find(s.seen_pids.begin(), s.seen_pids.end(), fused.id) == s.seen_pids.end();
        if (is_new) s.seen_pids.push_back(fused.id);
        const auto last = s.last_pid.find(idf.gt[g].id);
        if (last != s.last_pid.end() && last->second != fused.id) {
          ++tr.switches;
          tr.switches_to_new_id += is_new;
          tr.switch_min_distance_m = std::min(tr.switch_min_distance_m, nearest[g]);
        }
        s.last_pid[idf.gt[g].id] = fused.id;
        const Activity act = net.people().activity(static_cast<int>(g), t);
        const bool seated = act == Activity::kSitDown || act == Activity::kSit || act == Activity::kStandUp;
        PersonTrace& pt = tr.persons[g];
        pt.fused_id = fused.id;
        pt.mean_err_m = cost(static_cast<Eigen::Index>(g), a[g]);
        pt.views = fused.views;
        if (fused.joints[kMidHip].valid()) pt.mid_hip_error = fused.joints[kMidHip].pos - pt.mid_hip;
        for (int k = 0; k < kNumCocoJoints; ++k)
          if (fused.joints[k].valid()) {
            const double e = (fused.joints[k].pos - idf.gt[g].joints.col(k)).norm();
            if (e > pt.worst_err_m) pt.worst_err_m = e, pt.worst_joint = k;
            s.err_sum += e;
            tr.err_sum_m += e;
            ++tr.joints;
            ++s.result.mpjpe_joints;
            const int jc = static_cast<int>(joint_class(k));
            s.class_sum[jc] += e;
            ++s.class_n[jc];
            s.joint_errors.push_back(static_cast<float>(e));
            if (seated) s.seated_sum += e, ++s.seated_n;
            else s.other_sum += e, ++s.other_n;
            if (fused.joints[k].carried) ++s.carried_n;
            else s.measured_sum += e, ++s.measured_n;
          }
      }
    }
    s.gt_instances += static_cast<long>(idf.gt.size());
    if (o.trace) o.trace(tr);
    s.id_frames.push_back(std::move(idf));
  };

  double sim_ms = 0;
  for (int n = 0; n < o.frames; ++n) {
    auto t0 = clock_type::now();
    const SimFrame f = net.step();
    sim_ms += ms_since(t0);
    const int k = f.index;
    for (RowState& s : rows) {
      // Feedback that has arrived by now.
      t0 = clock_type::now();
      while (!s.pending.empty() && s.pending.front().due_frame <= k) {
        const PendingFeedback& p = s.pending.front();
        s.nodes[p.camera].apply(p.feedback, f.views[p.camera].frame.stamp);
        s.pending.pop_front();
      }
      s.sum.feedback_ms += ms_since(t0);
      auto& views = s.views[k];
      views.resize(rig.size());
      for (std::size_t c = 0; c < rig.size(); ++c) {
        t0 = clock_type::now();
        sensor::SensorOutput so = s.nodes[c].process(f.views[c].frame);
        s.sum.sensor_ms += ms_since(t0);
        for (const auto& p : so.poses.persons)
          for (const auto& kp : p.keypoints) s.result.occluded_joints_reported += kp.occluded;
        views[c] = so.poses;
        if (auto res = s.backend->push(so.poses)) {
          handle(s, *res, k);
          s.sum.pose_ms += s.backend->refresh_occlusion();  // 0 unless pose.deferred_occlusion (the live backend's place)
        }
        if (so.cloud) {
          s.sum.map_ms += s.backend->push(*so.cloud).ms;
          s.move_observed |= move && f.time_s >= move->at_s;
        }
      }
      s.views.erase(s.views.begin(), s.views.lower_bound(k - 15));
      // The moved object: map outputs after the move until its old place holds none of its class. An
      // output made before any cloud of the moved scene reached the map cannot show the move (with the
      // 1 Hz output in phase with the move at t = 10 s, one is published at the very frame of the move),
      // so the count starts with the first output that holds such a cloud.
      auto update = s.backend->map_update(f.stamp);
      if (update && move && !s.cleared) {
        long residual = 0;
        for (const auto& v : update->voxels) {
          const Eigen::Vector3d p = v.position.cast<double>();
          residual += v.cls == moved_class && inside(old_place, p, 0.05) && !inside(new_place, p, 0.05);
        }
        if (!s.move_observed) {
          s.result.moved_object_voxels_before = residual;
        } else {
          ++s.updates_after_move;
          s.result.moved_object_residual.push_back(residual);
          if (residual == 0) {
            s.cleared = true;
            s.result.moved_object_updates_to_clear = s.updates_after_move;
          }
        }
      }
    }
    if (o.progress) o.progress(n + 1, o.frames);
  }

  const double t_end = to_seconds(net.stamp_of(net.next_index() - 1) - nopt.start_stamp);
  for (RowState& s : rows) {
    RowResult& r = s.result;
    r.mpjpe_mm = r.mpjpe_joints ? 1000.0 * s.err_sum / r.mpjpe_joints : 0.0;
    for (int c = 0; c < 8; ++c) r.mpjpe_class_mm[c] = s.class_n[c] ? 1000.0 * s.class_sum[c] / s.class_n[c] : 0.0;
    if (!s.joint_errors.empty()) {
      auto mid = s.joint_errors.begin() + s.joint_errors.size() / 2;
      std::nth_element(s.joint_errors.begin(), mid, s.joint_errors.end());
      r.median_joint_error_mm = 1000.0 * *mid;
      r.joints_over_100mm = static_cast<double>(std::count_if(s.joint_errors.begin(), s.joint_errors.end(),
                                                              [](float e) { return e > 0.1f; })) /
                            s.joint_errors.size();
    }
    r.mpjpe_seated_mm = s.seated_n ? 1000.0 * s.seated_sum / s.seated_n : 0.0;
    r.mpjpe_not_seated_mm = s.other_n ? 1000.0 * s.other_sum / s.other_n : 0.0;
    r.seated_share = r.mpjpe_joints ? static_cast<double>(s.seated_n) / r.mpjpe_joints : 0.0;
    r.mpjpe_measured_mm = s.measured_n ? 1000.0 * s.measured_sum / s.measured_n : 0.0;
    r.carried_share = r.mpjpe_joints ? static_cast<double>(s.carried_n) / r.mpjpe_joints : 0.0;
    r.recall = s.gt_instances ? static_cast<double>(s.matched) / s.gt_instances : 0.0;
    r.id_switches = eval::count_id_switches(s.id_frames).switches;
    for (const auto& node : s.nodes) {
      r.readded += node.counters().readded;
      r.feedback_used += node.counters().feedback_used;
    }
    std::vector<eval::LabelledVoxel> voxels;
    for (const auto& v : map::occupied_voxels(s.backend->map())) voxels.push_back({v.position.cast<double>(), v.cls, v.prior});
    r.map = eval::map_class_accuracy(voxels, [&](const Eigen::Vector3d& p) {
      std::vector<int> c;
      surface_class_near(scene, p, t_end, o.surface_tolerance, &c);
      return c;
    });
    const double nf = std::max(1, o.frames);
    r.ms_per_frame = {sim_ms / nf, s.sum.sensor_ms / nf, s.sum.pose_ms / nf, s.sum.map_ms / nf, s.sum.feedback_ms / nf};
    out.rows.push_back(r);
  }
  out.frames = o.frames;
  out.sim_ms_per_frame = sim_ms / std::max(1, o.frames);
  return out;
}

}  // namespace edgescene::sim
