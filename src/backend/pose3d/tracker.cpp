#include "backend/pose3d/tracker.hpp"

#include <algorithm>
#include <cmath>

#include "core/hungarian.hpp"

namespace edgescene::pose3d {

Person3D Track::predict(Stamp t, double q) const {
  Person3D p = person;
  const double dt = std::max(0.0, to_seconds(t - stamp));
  for (int j = 0; j < kNumJoints; ++j) {
    if (!p.joints[j].valid()) continue;
    p.joints[j].pos += velocity[j] * dt;
    p.joints[j].cov.diagonal().array() += (q * dt) * (q * dt);
  }
  return p;
}

std::vector<int> Tracker::assign(const std::vector<Person3D>& dets, Stamp stamp) const {
  const int T = static_cast<int>(tracks_.size()), D = static_cast<int>(dets.size());
  if (T == 0 || D == 0) return std::vector<int>(D, -1);
  Eigen::MatrixXd C = Eigen::MatrixXd::Constant(D, T, 1e6);
  std::vector<Joint3D> predicted_hip(T);  // for the pelvis gate below
  for (int t = 0; t < T; ++t) {
    const Track& tr = tracks_[t];
    const double dt = std::max(o_.min_dt, to_seconds(stamp - tr.stamp));
    const Person3D pred = tr.predict(stamp, 0);
    predicted_hip[t] = pred.joints[kMidHip];
    for (int d = 0; d < D; ++d) {
      double sum = 0;
      int n = 0;
      for (int j = 0; j < kNumJoints; ++j) {
        if (dets[d].joints[j].conf <= o_.min_conf || !pred.joints[j].valid()) continue;
        sum += (dets[d].joints[j].pos - pred.joints[j].pos).norm() / (o_.velocity_sigma[j] * dt);
        ++n;
      }
      if (n) C(d, t) = sum / n;
    }
  }
  std::vector<int> a = solve_assignment(C, o_.max_cost);
  if (o_.min_separation <= 0) return a;
  // Pelvis gating: the cost compares all joints, so an estimate with a few wild limbs misses its own
  // track and would open a second one beside it; the two then take turns (an id switch each time).
  auto hip = [](const Person3D& p) -> const Joint3D& { return p.joints[kMidHip]; };
  std::vector<bool> claimed(T, false);
  for (int t : a)
    if (t >= 0) claimed[t] = true;
  for (int d = 0; d < D; ++d) {
    if (a[d] >= 0 || !hip(dets[d]).valid()) continue;
    const Eigen::Vector2d h = hip(dets[d]).pos.head<2>();
    auto near = [&](const Joint3D& j) { return j.valid() && (j.pos.head<2>() - h).norm() < o_.min_separation; };
    for (int e = 0; e < D && a[d] == -1; ++e)
      if (e != d && a[e] >= 0 && near(hip(dets[e]))) a[d] = kDuplicate;
    for (int t = 0; t < T && a[d] == -1; ++t)
      if (!claimed[t] && near(predicted_hip[t])) a[d] = t, claimed[t] = true;
  }
  return a;
}

void Tracker::update_motion(Track& tr, const Person3D& det, Stamp stamp) const {
  const double dt = std::max(0.0, to_seconds(stamp - tr.stamp));
  for (int j = 0; j < kNumJoints; ++j) {
    const Joint3D& m = det.joints[j];
    if (!tr.person.joints[j].valid()) {  // (re)appearing joint: velocity unknown
      tr.velocity[j].setZero();
      tr.motion[j] = initial_motion(m.cov, o_.initial_velocity_sigma);
      if (m.valid()) tr.joint_stamp[j] = stamp;
      continue;
    }
    Matrix6d P = propagate_motion(tr.motion[j], dt, o_.acceleration_noise[j]);
    if (m.valid() && !m.carried) {
      // The refined position is the posterior given the prediction; its covariance that of the
      // measurement fused with the prediction (the bone factors' information is left out: conservative).
      const Eigen::Vector3d predicted = tr.person.joints[j].pos + tr.velocity[j] * dt;
      const Eigen::Matrix3d post = fused_position_covariance(P.topLeftCorner<3, 3>(), m.cov);
      if (post.allFinite()) {
        condition_on_position(predicted, tr.velocity[j], P, m.pos, post);
      } else {  // a degenerate measurement covariance: restart the joint
        tr.velocity[j].setZero();
        P = initial_motion(P.topLeftCorner<3, 3>(), o_.initial_velocity_sigma);
      }
      tr.joint_stamp[j] = stamp;
    }
    tr.motion[j] = P;  // carried or missing: the prediction goes on (a missing joint restarts when it returns)
  }
}

void Tracker::update_differences(Track& tr, const Person3D& det, Stamp stamp) const {
  const double dt = to_seconds(stamp - tr.stamp);
  for (int j = 0; j < kNumJoints; ++j) {
    const bool now = det.joints[j].valid() && !det.joints[j].carried;
    if (!now) continue;  // keep the velocity: carried joints move on with it
    const bool measured_last = tr.joint_stamp[j] == tr.stamp && tr.person.joints[j].valid();
    if (measured_last && dt > 1e-6) {
      auto& h = tr.vel_history[j];
      std::rotate(h.rbegin(), h.rbegin() + 1, h.rend());
      h[0] = (det.joints[j].pos - tr.person.joints[j].pos) / dt;
      tr.vel_count[j] = std::min(tr.vel_count[j] + 1, o_.velocity_window);
      Eigen::Vector3d v = Eigen::Vector3d::Zero();
      for (int k = 0; k < tr.vel_count[j]; ++k) v += h[k];
      tr.velocity[j] = v / tr.vel_count[j];
    } else {
      tr.vel_count[j] = 0;
      tr.velocity[j].setZero();
    }
    tr.joint_stamp[j] = stamp;
  }
}

SkeletonPrior Tracker::prior(int index, Stamp stamp) const {
  const Track& tr = tracks_[index];
  SkeletonPrior p;
  p.predicted = tr.predict(stamp, 0);
  for (int j = 0; j < kNumJoints; ++j) p.age[j] = to_seconds(stamp - tr.joint_stamp[j]);
  if (!o_.body.absolute_bone_priors) p.bones = &tr.bones;
  if (o_.motion_filter) {
    const double dt = std::max(0.0, to_seconds(stamp - tr.stamp));
    for (int j = 0; j < kNumJoints; ++j)
      if (p.predicted.joints[j].valid())
        p.predicted.joints[j].cov = propagate_position_covariance(tr.motion[j], dt, o_.acceleration_noise[j]);
    p.motion_covariance = true;
  }
  return p;
}

std::vector<Person3D> Tracker::update(const std::vector<Person3D>& dets, const std::vector<int>& assignment,
                                      Stamp stamp, const std::vector<Person3D>* measured) {
  for (std::size_t d = 0; d < dets.size(); ++d) {
    const Person3D& det = dets[d];
    const Person3D& raw = measured && d < measured->size() ? (*measured)[d] : det;
    const int ti = assignment[d];
    if (ti == kDuplicate) continue;
    if (ti < 0) {
      Track tr;
      tr.id = next_id_++;
      tr.person = det;
      tr.stamp = stamp;
      tr.observations = 1;
      for (int j = 0; j < kNumJoints; ++j) {
        tr.velocity[j].setZero();
        tr.joint_stamp[j] = det.joints[j].valid() ? stamp : 0;
        tr.motion[j] = initial_motion(det.joints[j].cov, o_.initial_velocity_sigma);
      }
      tr.body.initialise(raw, o_.body);
      tr.body.update(raw, o_.body);
      tr.bones = tr.body.lengths(o_.body);
      tr.confirmed = o_.confirm_observations <= 1 ||
                     (det.num_valid() >= o_.instant_confirm_joints && det.views >= o_.instant_confirm_views);
      tracks_.push_back(tr);
      continue;
    }
    Track& tr = tracks_[ti];
    if (o_.motion_filter)
      update_motion(tr, det, stamp);
    else
      update_differences(tr, det, stamp);
    tr.body.update(raw, o_.body);
    tr.bones = tr.body.lengths(o_.body);
    const int id = tr.id;
    tr.person = det;
    tr.person.id = id;
    tr.stamp = stamp;
    ++tr.observations;
    if (tr.observations >= o_.confirm_observations) tr.confirmed = true;
  }
  // Deaths.
  tracks_.erase(std::remove_if(tracks_.begin(), tracks_.end(),
                               [&](const Track& t) { return to_seconds(stamp - t.stamp) > o_.timeout; }),
                tracks_.end());
  // Merge duplicates: the merged track has the older (lower) id. Both seen now (the original's rule):
  // the older keeps its state. One seen now and one not (ours, merge_unseen): the unseen track's
  // prediction coincides with a person just measured, so the two are one person; the seen track's
  // state goes on under the older id. Otherwise the unseen duplicate lives on until its timeout and
  // takes the next measurement whenever it happens to be the cheaper match, switching ids back and forth.
  for (std::size_t a = 0; a < tracks_.size(); ++a)
    for (std::size_t b = a + 1; b < tracks_.size();) {
      const bool a_now = tracks_[a].stamp == stamp, b_now = tracks_[b].stamp == stamp;
      bool duplicate = false;
      if (a_now && b_now) {
        duplicate = tracks_[a].person.mean_distance(tracks_[b].person) < o_.merge_distance;
      } else if (o_.merge_unseen && (a_now || b_now)) {
        const Track& seen = a_now ? tracks_[a] : tracks_[b];
        const Track& unseen = a_now ? tracks_[b] : tracks_[a];
        duplicate = seen.person.mean_distance(unseen.predict(stamp, 0)) < o_.merge_distance;
      }
      if (!duplicate) {
        ++b;
        continue;
      }
      const bool older_a = tracks_[a].id < tracks_[b].id;
      const bool state_a = a_now && b_now ? older_a : a_now;
      Track merged = state_a ? tracks_[a] : tracks_[b];
      const Track& other = state_a ? tracks_[b] : tracks_[a];
      merged.id = std::min(tracks_[a].id, tracks_[b].id);
      merged.person.id = merged.id;
      merged.confirmed = merged.confirmed || other.confirmed;
      merged.observations = std::max(merged.observations, other.observations);
      tracks_[a] = std::move(merged);
      tracks_.erase(tracks_.begin() + static_cast<long>(b));
    }
  std::vector<Person3D> out;
  for (const Track& t : tracks_)
    if (t.confirmed && t.stamp == stamp) {
      out.push_back(t.person);
      out.back().id = t.id;
    }
  std::sort(out.begin(), out.end(), [](const Person3D& a, const Person3D& b) { return a.id < b.id; });
  return out;
}

}  // namespace edgescene::pose3d
