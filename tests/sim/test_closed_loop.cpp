#include <gtest/gtest.h>

#include "backend/backend_node.hpp"
#include "sensor/sensor_node.hpp"
#include "sensor/sensor_node_options.hpp"
#include "sim/closed_loop.hpp"
#include "sim/hall_rig.hpp"

namespace edgescene::sim {
namespace {

VirtualSensorNetwork small_network(std::uint64_t seed, int cameras = 8, int rgbd = 2) {
  VirtualNetworkOptions o;
  o.seed = seed;
  o.people.seed = seed;
  o.people.persons = 3;
  o.thermal = false;
  HallRigOptions r;
  r.cameras = cameras;
  r.rgbd = rgbd;
  return make_default_network(o, r);
}

TEST(VirtualNetwork, SameSeedSameFramesBitForBit) {
  auto a = small_network(4), b = small_network(4), c = small_network(5);
  bool differs = false;
  for (int k = 0; k < 3; ++k) {
    const SimFrame fa = a.step(), fb = b.step(), fc = c.step();
    ASSERT_EQ(fa.views.size(), fb.views.size());
    for (std::size_t v = 0; v < fa.views.size(); ++v) {
      const auto &x = fa.views[v].frame, &y = fb.views[v].frame;
      EXPECT_EQ(x.stamp, y.stamp);
      ASSERT_EQ(x.persons.size(), y.persons.size());
      for (std::size_t p = 0; p < x.persons.size(); ++p) EXPECT_EQ(x.persons[p].heat, y.persons[p].heat);
      EXPECT_EQ(x.depth.data, y.depth.data);
      EXPECT_EQ(x.segmentation.data, y.segmentation.data);
      differs |= x.stamp != fc.views[v].frame.stamp;
    }
  }
  EXPECT_TRUE(differs) << "another seed should give other noise";
}

// Every simulated output goes through the real sensor and backend types and code, without any of
// their input checks complaining.
TEST(VirtualNetwork, OutputsPassTheRealSensorNodeAndBackend) {
  auto net = small_network(1);
  const Rig& rig = net.rig();
  std::vector<sensor::SensorNode> nodes;
  for (const Camera& c : rig.cameras) nodes.emplace_back(c, sensor::SensorNodeOptions{});
  const map::VoxelMap prior = make_prior_map(net.scene());
  BackendNode backend(rig, {}, &prior);
  int clouds = 0, fused = 0, persons = 0;
  for (int k = 0; k < 40; ++k) {
    const SimFrame f = net.step();
    for (std::size_t c = 0; c < rig.size(); ++c) {
      const sensor::HeatmapFrame& hf = f.views[c].frame;
      for (const auto& h : hf.persons) ASSERT_TRUE(h.consistent());
      if (rig.cameras[c].kind == CameraKind::kRgbd) {
        EXPECT_FALSE(hf.depth.empty());
      }
      const sensor::SensorOutput out = nodes[c].process(hf);
      persons += static_cast<int>(out.poses.persons.size());
      if (auto r = backend.push(out.poses)) fused += static_cast<int>(r->fused.persons.size());
      if (out.cloud) {
        ++clouds;
        EXPECT_TRUE(backend.push(*out.cloud).accepted);
      }
    }
  }
  for (const auto& n : nodes) {
    EXPECT_EQ(n.counters().bad_heatmaps, 0);
    EXPECT_EQ(n.counters().bad_depth, 0);
    EXPECT_EQ(n.counters().bad_logits, 0);
  }
  EXPECT_EQ(backend.rejected_views(), 0);
  EXPECT_EQ(backend.rejected_clouds(), 0);
  EXPECT_GE(clouds, 2);  // each of the two RGB-D sensors sends one within any second
  EXPECT_GT(persons, 40 * 3);
  EXPECT_GT(fused, 20 * 3);
}

TEST(ClosedLoop, SameSeedSameTable) {
  ClosedLoopOptions o;
  o.frames = 25;
  auto run = [&](std::uint64_t seed) {
    auto net = small_network(seed, 20, 4);  // the paper's rig, 3 persons
    return run_closed_loop(net, o);
  };
  const ClosedLoopResult a = run(3), b = run(3);
  ASSERT_EQ(a.rows.size(), 4u);
  for (std::size_t r = 0; r < a.rows.size(); ++r) {
    EXPECT_EQ(a.rows[r].reprojection.sum_px, b.rows[r].reprojection.sum_px);
    EXPECT_EQ(a.rows[r].reprojection.count, b.rows[r].reprojection.count);
    EXPECT_EQ(a.rows[r].mpjpe_mm, b.rows[r].mpjpe_mm);
    EXPECT_EQ(a.rows[r].id_switches, b.rows[r].id_switches);
    EXPECT_EQ(a.rows[r].map.correct, b.rows[r].map.correct);
    EXPECT_GT(a.rows[r].results, 15);
    EXPECT_GT(a.rows[r].reprojection.associated, 0);
    // A working loop (matches are gated at 0.5 m mean error), not a bound on quality: the first
    // second of a run (track start-up) measured up to 130 mm (seed 3).
    EXPECT_LT(a.rows[r].mpjpe_mm, 200);
  }
  EXPECT_GT(a.rows[1].feedback_used, 0);
  EXPECT_EQ(a.rows[0].feedback_used, 0);
}

// The hall's chair carried away at t = 2 s, in phase with the 1 Hz map output: the output published at
// the very frame of the move holds no cloud of the moved scene and is not counted; the chair, mapped
// before, is gone from its old place within the 3 updates the target allows.
TEST(ClosedLoop, MovedChairIsCountedFromTheFirstOutputThatSawTheMove) {
  HallScene scene = default_hall();
  ASSERT_FALSE(scene.moves.empty());
  scene.moves.resize(1);
  scene.moves[0].at_s = 2.0;
  RigExtras extras;
  Rig rig = make_hall_rig(scene, {}, &extras);  // the paper's 20 cameras, 4 RGB-D
  VirtualNetworkOptions no;
  no.seed = no.people.seed = 2;
  no.people.persons = 3;
  no.thermal = false;
  VirtualSensorNetwork net(std::move(scene), std::move(rig), std::move(extras), no);
  ClosedLoopOptions o;
  o.frames = 30 * 7;
  o.rows = {table1_rows().back()};
  const ClosedLoopResult res = run_closed_loop(net, o);
  const RowResult& r = res.rows.at(0);
  EXPECT_GE(r.moved_object_voxels_before, 20) << "the chair was mapped before the move";
  ASSERT_FALSE(r.moved_object_residual.empty());
  EXPECT_LT(r.moved_object_residual.front(), r.moved_object_voxels_before)
      << "the first counted output already holds a cloud of the moved scene";
  EXPECT_GE(r.moved_object_updates_to_clear, 1);
  EXPECT_LE(r.moved_object_updates_to_clear, 3);
  EXPECT_EQ(static_cast<int>(r.moved_object_residual.size()), r.moved_object_updates_to_clear);
  EXPECT_EQ(r.moved_object_residual.back(), 0);
}

}  // namespace
}  // namespace edgescene::sim
