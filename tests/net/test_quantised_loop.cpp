// The quantised joint records (Keypoint25DQ, FeedbackJoint25DQ) must not change what the backend
// computes beyond what their steps explain: the same simulated frames run through two closed loops,
// sensor → codec → backend → codec → sensor, one with the float records and one with the quantised
// records, and the fused skeletons are compared frame by frame.
#include <random>
#include <gtest/gtest.h>

#include <algorithm>
#include <deque>
#include <iostream>

#include "backend/backend_node.hpp"
#include "net/codec.hpp"
#include "sensor/sensor_node.hpp"
#include "sim/closed_loop.hpp"
#include "sim/virtual_network.hpp"

namespace edgescene::net {
namespace {

template <class T>
T through(const T& in, int mode) {
  if (mode == 0) return in;
  const bool quantised = mode == 2;  // mode 3: float records (plus jitter, see jittered())
  CodecOptions o;
  o.quantise_joints = quantised;
  std::string why;
  auto m = decode(encode(in, {}, o), &why);
  EXPECT_TRUE(m) << why;
  return std::get<T>(m->body);
}

// The control for the chaos of the closed loop: float records whose pixels move by a uniform
// ±1/16 px, the quantisation's largest rounding error at 1/8 px steps.
PoseView jittered(PoseView v, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0 / 16, 1.0 / 16);
  for (Person2D& p : v.persons)
    for (Keypoint2D& k : p.keypoints)
      if (k.valid()) k.px += Eigen::Vector2d(u(rng), u(rng));
  return v;
}

struct Loop {
  int mode;
  std::mt19937 rng{5};
  std::vector<sensor::SensorNode> nodes;
  std::unique_ptr<BackendNode> backend;
  std::deque<Feedback> pending;  // applied before the next frame (one frame of loop delay)
  std::vector<pose3d::PoseFrameResult> results;
};

struct Comparison {
  double mpjpe_a = 0, mpjpe_b = 0;  // against the simulator's truth (m)
  long found_a = 0, found_b = 0, truth = 0;
  std::vector<double> diffs;        // matched joints of matched persons, a vs b (m)
  long unmatched = 0, persons = 0;  // fused persons without a counterpart within 0.2 m
};

// Mean error of the fused persons against the truth (nearest within 0.5 m), COCO joints.
void score(const Persons3D& fused, const Persons3D& truth, double& err, long& found) {
  for (const Person3D& g : truth.persons) {
    const Person3D* best = nullptr;
    double d = 0.5;
    for (const Person3D& p : fused.persons)
      if (double x = p.mean_distance(g); x < d) d = x, best = &p;
    if (best) err += d, ++found;
  }
}

Comparison compare(const Loop& a, const Loop& b, const std::vector<Persons3D>& truth) {
  Comparison c;
  for (std::size_t i = 0; i < a.results.size(); ++i) {
    const Persons3D &x = a.results[i].fused, &y = b.results[i].fused;
    EXPECT_EQ(a.results[i].stamp, b.results[i].stamp);
    score(x, truth[i], c.mpjpe_a, c.found_a);
    score(y, truth[i], c.mpjpe_b, c.found_b);
    c.truth += static_cast<long>(truth[i].persons.size());
    for (const Person3D& p : x.persons) {
      ++c.persons;
      const Person3D* q = nullptr;
      double d = 0.2;
      for (const Person3D& r : y.persons)
        if (double m = p.mean_distance(r); m < d) d = m, q = &r;
      if (!q) {
        ++c.unmatched;
        continue;
      }
      for (int j = 0; j < kNumJoints; ++j)
        if (p.joints[j].valid() && q->joints[j].valid()) c.diffs.push_back((p.joints[j].pos - q->joints[j].pos).norm());
    }
  }
  c.mpjpe_a /= std::max(1L, c.found_a);
  c.mpjpe_b /= std::max(1L, c.found_b);
  std::sort(c.diffs.begin(), c.diffs.end());
  return c;
}

double at(const std::vector<double>& v, double q) {
  return v.empty() ? 0 : v[static_cast<std::size_t>(q * (v.size() - 1))];
}

TEST(QuantisedRecords, ClosedLoopResultsStayWithinTheQuantisation) {
  sim::VirtualNetworkOptions o;
  o.seed = 3;
  o.people.seed = 3;
  o.people.persons = 4;
  o.thermal = false;
  sim::HallRigOptions r;
  r.cameras = 8;
  r.rgbd = 2;
  sim::VirtualSensorNetwork net = sim::make_default_network(o, r);
  const Rig& rig = net.rig();
  const map::VoxelMap prior = sim::make_prior_map(net.scene());
  // 0: no codec (doubles), 1: float records, 2: quantised records, 3: float records + pixel jitter.
  std::vector<Loop> loops(4);
  for (int i = 0; i < 4; ++i) {
    loops[i].mode = i;
    for (const Camera& c : rig.cameras) loops[i].nodes.emplace_back(c, sensor::SensorNodeOptions{});
    loops[i].backend = std::make_unique<BackendNode>(rig, BackendNodeOptions{}, &prior);
  }
  std::vector<Persons3D> truth;
  std::size_t pose_bytes[4] = {0, 0, 0, 0};
  for (int k = 0; k < 150; ++k) {
    const sim::SimFrame f = net.step();
    std::size_t fused_before = loops[0].results.size();
    for (Loop& l : loops) {
      for (const Feedback& fb : l.pending) {
        const int c = rig.index_of(fb.camera_id);
        ASSERT_GE(c, 0);
        l.nodes[c].apply(through(fb, l.mode), f.views[c].frame.stamp);
      }
      l.pending.clear();
      for (std::size_t c = 0; c < rig.size(); ++c) {
        const sensor::SensorOutput out = l.nodes[c].process(f.views[c].frame);
        CodecOptions co;
        co.quantise_joints = l.mode == 2;
        pose_bytes[l.mode] += encode(out.poses, {}, co).size();
        const PoseView sent = l.mode == 3 ? jittered(through(out.poses, l.mode), l.rng) : through(out.poses, l.mode);
        if (auto res = l.backend->push(sent)) {
          for (const Feedback& fb : res->feedback) l.pending.push_back(fb);
          l.results.push_back(std::move(*res));
        }
        if (out.cloud) l.backend->push(*out.cloud);  // clouds: the same in all loops
      }
    }
    if (loops[0].results.size() > fused_before)
      truth.push_back(f.truth);  // the set completes with the frame's last view
  }
  ASSERT_EQ(loops[0].results.size(), truth.size());
  for (const Loop& l : loops) ASSERT_EQ(l.results.size(), truth.size());
  ASSERT_GT(truth.size(), 120u);
  const Comparison ref = compare(loops[0], loops[1], truth), q = compare(loops[1], loops[2], truth),
                   ctl = compare(loops[1], loops[3], truth);
  std::cout << "doubles vs float records: median " << at(ref.diffs, 0.5) * 1e3 << " mm, p95 "
            << at(ref.diffs, 0.95) * 1e3 << " mm, unmatched " << ref.unmatched << " of " << ref.persons << "\n"
            << "float vs quantised records: median " << at(q.diffs, 0.5) * 1e3 << " mm, p95 " << at(q.diffs, 0.95) * 1e3
            << " mm, unmatched " << q.unmatched << " of " << q.persons << "; MPJPE " << q.mpjpe_a * 1e3 << " → "
            << q.mpjpe_b * 1e3 << " mm, found " << q.found_a << " → " << q.found_b << " of " << q.truth
            << "; pose bytes " << pose_bytes[1] << " → " << pose_bytes[2] << "\n"
            << "float vs jittered float records (control): median " << at(ctl.diffs, 0.5) * 1e3 << " mm, p95 "
            << at(ctl.diffs, 0.95) * 1e3 << " mm, unmatched " << ctl.unmatched << " of " << ctl.persons << "; MPJPE "
            << ctl.mpjpe_a * 1e3 << " → " << ctl.mpjpe_b * 1e3 << " mm\n";
  // The backend's decisions (view association, inlier gates, track birth) have thresholds, so a
  // sub-pixel change flips one now and then and the closed loop carries it on (measured: median joint
  // difference ≈ 2 mm but p95 ≈ 0.15 m, where float32 alone gives 0.01 mm): the bound is therefore on
  // accuracy against the truth and on the bulk of the joints, not on every joint, and relative to a
  // control loop that perturbs the float records by the quantisation's own magnitude (±1/16 px): the
  // quantised loop must not diverge more than twice as much as that. 1/16 px at f ≈ 420 px and
  // 3–15 m is 0.4–2 mm per view before the views are combined.
  ASSERT_GT(q.diffs.size(), 2000u);
  EXPECT_LT(at(q.diffs, 0.5), 0.005);
  EXPECT_LE(q.unmatched, std::max(q.persons / 20, 2 * ctl.unmatched + q.persons / 50));
  EXPECT_LT(std::abs(q.mpjpe_b - q.mpjpe_a), std::max(0.001, 2 * std::abs(ctl.mpjpe_b - ctl.mpjpe_a) + 0.001));
  // And quantisation never costs more than 5 mm of accuracy. One-sided: the loop's own divergence
  // (the control above) moves MPJPE by ≈ 6 mm either way in this scene (measured 88.7 → 82.5 mm).
  EXPECT_LT(q.mpjpe_b - q.mpjpe_a, 0.005);
  EXPECT_NEAR(static_cast<double>(q.found_b), static_cast<double>(q.found_a), 0.01 * q.truth);
  EXPECT_LT(static_cast<double>(pose_bytes[2]), 0.55 * static_cast<double>(pose_bytes[1]));
}

}  // namespace
}  // namespace edgescene::net
