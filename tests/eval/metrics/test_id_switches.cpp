#include <gtest/gtest.h>

#include "eval/metrics/id_switches.hpp"

namespace edgescene::eval {
namespace {

// A 3-joint "pose" centred at x (m).
IdPose at(int id, double x) {
  IdPose p;
  p.id = id;
  p.joints.resize(3, 3);
  p.joints << x, x + 0.2, x - 0.2, 0, 0, 0, 1.0, 1.5, 0.5;
  return p;
}

TEST(IdSwitches, StableTracksHaveNoSwitches) {
  std::vector<IdFrame> frames;
  for (int f = 0; f < 10; ++f) frames.push_back({{at(0, 0.01 * f), at(1, 3 + 0.01 * f)}, {at(5, 0.01 * f), at(9, 3)}});
  const auto r = count_id_switches(frames);
  EXPECT_EQ(r.switches, 0);
  EXPECT_EQ(r.gt_instances, 20);
  EXPECT_EQ(r.matched, 20);
  ASSERT_EQ(r.actors.size(), 2u);
  EXPECT_EQ(r.actors[0].pred_ids, std::vector<int>{5});
  EXPECT_EQ(r.actors[1].pred_ids, std::vector<int>{9});
}

TEST(IdSwitches, SwapAndReacquisitionAreCounted) {
  std::vector<IdFrame> frames;
  // Frames 0–2: ids 5/9. Frames 3–4: swapped (both actors switch). Frame 5: actor 0 unmatched
  // (prediction far away). Frame 6: actor 0 reacquired under a new id 7 (one more switch).
  for (int f = 0; f < 3; ++f) frames.push_back({{at(0, 0), at(1, 3)}, {at(5, 0), at(9, 3)}});
  for (int f = 3; f < 5; ++f) frames.push_back({{at(0, 0), at(1, 3)}, {at(9, 0), at(5, 3)}});
  frames.push_back({{at(0, 0), at(1, 3)}, {at(9, 1.5), at(5, 3)}});
  frames.push_back({{at(0, 0), at(1, 3)}, {at(7, 0.05), at(5, 3)}});
  const auto r = count_id_switches(frames);
  ASSERT_EQ(r.actors.size(), 2u);
  EXPECT_EQ(r.actors[0].switches, 2);  // 5 → 9, (gap), 9 → 7
  EXPECT_EQ(r.actors[1].switches, 1);  // 9 → 5
  EXPECT_EQ(r.switches, 3);
  EXPECT_EQ(r.actors[0].matched, 6);
  EXPECT_EQ(r.actors[0].pred_ids, (std::vector<int>{5, 9, 7}));
}

TEST(IdSwitches, GapDoesNotResetTheLastId) {
  // Matched as 5, unmatched for two frames, matched as 5 again: no switch.
  std::vector<IdFrame> frames = {
      {{at(0, 0)}, {at(5, 0)}}, {{at(0, 0)}, {}}, {{at(0, 0)}, {at(5, 2)}}, {{at(0, 0)}, {at(5, 0.1)}}};
  const auto r = count_id_switches(frames);
  EXPECT_EQ(r.switches, 0);
  EXPECT_EQ(r.actors[0].frames, 4);
  EXPECT_EQ(r.actors[0].matched, 2);
}

TEST(IdSwitches, GateAndOneToOneMatching) {
  // One prediction between two actors: only one of them can take it (one-to-one).
  const auto one = count_id_switches({{{at(0, 0), at(1, 0.3)}, {at(4, 0.1)}}});
  EXPECT_EQ(one.matched, 1);
  // A 0.45 m offset is inside the default 0.5 m gate, 0.55 m is not.
  EXPECT_EQ(count_id_switches({{{at(0, 0)}, {at(4, 0.45)}}}).matched, 1);
  EXPECT_EQ(count_id_switches({{{at(0, 0)}, {at(4, 0.55)}}}).matched, 0);
  IdSwitchOptions wide;
  wide.max_mean_error_m = 1.0;
  EXPECT_EQ(count_id_switches({{{at(0, 0)}, {at(4, 0.55)}}}, wide).matched, 1);
}

TEST(IdSwitches, InvalidJointsAreIgnoredInTheError) {
  IdPose gt = at(0, 0), pred = at(3, 0);
  pred.joints(0, 2) += 10;           // one joint wildly off...
  pred.valid = {true, true, false};  // ...but flagged invalid
  EXPECT_DOUBLE_EQ(mean_joint_error(gt, pred), 0.0);
  pred.valid = {false, false, false};
  EXPECT_TRUE(std::isinf(mean_joint_error(gt, pred)));
  EXPECT_EQ(count_id_switches({{{gt}, {pred}}}).matched, 0);
}

TEST(IdSwitches, FromPerson3D) {
  Person3D p;
  p.id = 12;
  p.joints[kNose].pos = {1, 2, 3};
  p.joints[kNose].conf = 0.9;
  const IdPose q = id_pose(p);
  EXPECT_EQ(q.id, 12);
  EXPECT_EQ(q.joints.cols(), kNumJoints);
  EXPECT_TRUE(q.valid[kNose]);
  EXPECT_FALSE(q.valid[kNeck]);
}

}  // namespace
}  // namespace edgescene::eval
