#include <gtest/gtest.h>

#include <cmath>

#include "eval/datasets/shelf_gt.hpp"
#include "eval/metrics/shelf_pcp.hpp"
#include "eval/metrics/shelf_fixture.hpp"
#include "test_data.hpp"

namespace edgescene::eval {
namespace {

using edgescene::test::standing;

TEST(ShelfPcp, PerfectPoseScores100) {
  const ShelfPose gt = ShelfPose::complete(standing(), 0);
  const auto r = evaluate_shelf_pcp({PcpFrame{{gt}, {ShelfPose::complete(standing(), 7)}}});
  ASSERT_EQ(r.actors.size(), 1u);
  EXPECT_DOUBLE_EQ(r.actors[0].pcp(), 100.0);
  EXPECT_DOUBLE_EQ(r.actors[0].mpjpe_mm(), 0.0);
  EXPECT_DOUBLE_EQ(r.average, 100.0);
}

TEST(ShelfPcp, DisplacedWristFailsOneLimbOnly) {
  // R-wrist moved by 0.3 m: lower arm length 0.27 m, mean end-point error 0.15 > 0.135 → wrong.
  Shelf14 p = standing();
  p.col(6).x() -= 0.30;
  const auto r = evaluate_shelf_pcp({PcpFrame{{ShelfPose::complete(standing(), 0)}, {ShelfPose::complete(p)}}});
  EXPECT_DOUBLE_EQ(r.actors[0].pcp(), 90.0);
  EXPECT_EQ(r.actors[0].part_correct[4], 0);  // r_lower_arm
  EXPECT_NEAR(r.actors[0].mpjpe_mm(), 300.0 / 14, 1e-9);
}

TEST(ShelfPcp, AverageAndStrictTestsDiffer) {
  // Elbow error 0.14 m, shoulder error 0: mean 0.07 ≤ 0.5·0.30 passes the average test, but for the
  // lower arm (0.27 m, limit 0.135) the strict test fails on the elbow end.
  Shelf14 p = standing();
  p.col(7).x() -= 0.14;
  const std::vector<PcpFrame> f = {PcpFrame{{ShelfPose::complete(standing(), 0)}, {ShelfPose::complete(p)}}};
  EXPECT_DOUBLE_EQ(evaluate_shelf_pcp(f).actors[0].pcp(), 100.0);
  ShelfPcpOptions strict;
  strict.test = PartTest::kStrict;
  const auto r = evaluate_shelf_pcp(f, strict);
  EXPECT_DOUBLE_EQ(r.actors[0].pcp(), 90.0);
  EXPECT_EQ(r.actors[0].part_correct[4], 0);  // lower arm 0.27 m: 0.14 > 0.135
  EXPECT_EQ(r.actors[0].part_correct[5], 1);  // upper arm 0.30 m: 0.14 ≤ 0.15
}

// Each wrong part is listed with its frame and margin; a frame without a prediction lists all ten.
TEST(ShelfPcp, LostPartsNameFrameAndMargin) {
  Shelf14 p = standing();
  p.col(6).x() -= 0.30;  // R-wrist: lower arm error (0 + 0.30) / 2 against 0.5 × 0.27
  const ShelfPose gt = ShelfPose::complete(standing(), 0);
  const auto r = evaluate_shelf_pcp({PcpFrame{{gt}, {ShelfPose::complete(standing())}},
                                     PcpFrame{{gt}, {ShelfPose::complete(p)}}, PcpFrame{{gt}, {}}});
  const auto& lost = r.actors[0].lost;
  ASSERT_EQ(lost.size(), 11u);
  EXPECT_EQ(static_cast<int>(lost.size()), kShelfParts * r.actors[0].frames - r.actors[0].correct());
  EXPECT_EQ(lost[0].frame, 1);
  EXPECT_STREQ(shelf_part_name(lost[0].part), "r_lower_arm");
  EXPECT_NEAR(lost[0].error_m, 0.15, 1e-9);
  EXPECT_NEAR(lost[0].limit_m, 0.5 * (standing().col(6) - standing().col(7)).norm(), 1e-12);
  for (std::size_t i = 1; i < lost.size(); ++i) {
    EXPECT_EQ(lost[i].frame, 2);
    EXPECT_EQ(lost[i].part, static_cast<int>(i) - 1);
    EXPECT_TRUE(std::isnan(lost[i].error_m));
  }
}

TEST(ShelfPcp, MissingPredictionCountsAsWrong) {
  const ShelfPose gt = ShelfPose::complete(standing(), 0);
  const auto r = evaluate_shelf_pcp({PcpFrame{{gt}, {ShelfPose::complete(standing(), 1)}}, PcpFrame{{gt}, {}}});
  EXPECT_EQ(r.actors[0].frames, 2);
  EXPECT_EQ(r.actors[0].matched, 1);
  EXPECT_DOUBLE_EQ(r.actors[0].pcp(), 50.0);
  EXPECT_DOUBLE_EQ(evaluate_shelf_pcp({PcpFrame{{gt}, {}}}).actors[0].pcp(), 0.0);
}

TEST(ShelfPcp, NearestPredictionIsMatchedAndFarOneIgnored) {
  const ShelfPose a = ShelfPose::complete(standing(0, 0), 0);
  const ShelfPose b = ShelfPose::complete(standing(2, 0), 2);
  // Predictions: a far one (5 m away) listed first, then one exactly on each actor.
  const std::vector<ShelfPose> pred = {ShelfPose::complete(standing(7, 0)), ShelfPose::complete(standing(2, 0)),
                                       ShelfPose::complete(standing(0, 0))};
  EXPECT_EQ(nearest_prediction(a, pred), 2);
  EXPECT_EQ(nearest_prediction(b, pred), 1);
  const auto r = evaluate_shelf_pcp({PcpFrame{{a, b}, pred}});
  EXPECT_DOUBLE_EQ(r.find(0)->pcp(), 100.0);
  EXPECT_DOUBLE_EQ(r.find(2)->pcp(), 100.0);
  // Only a far prediction: it is still the nearest, and every part is wrong.
  const auto far = evaluate_shelf_pcp({PcpFrame{{a}, {ShelfPose::complete(standing(7, 0))}}});
  EXPECT_EQ(far.actors[0].matched, 1);
  EXPECT_DOUBLE_EQ(far.actors[0].pcp(), 0.0);
  // ... but it can be kept out of the MPJPE.
  ShelfPcpOptions gated;
  gated.mpjpe_max_error_m = 0.5;
  EXPECT_TRUE(std::isnan(
      evaluate_shelf_pcp({PcpFrame{{a}, {ShelfPose::complete(standing(7, 0))}}}, gated).actors[0].mpjpe_mm()));
}

TEST(ShelfPcp, NoOneToOneConstraint) {
  // Two GT actors close together, one prediction: both match it (VoxelPose protocol).
  const ShelfPose a = ShelfPose::complete(standing(0, 0), 0);
  const ShelfPose b = ShelfPose::complete(standing(0.05, 0), 1);
  const auto r = evaluate_shelf_pcp({PcpFrame{{a, b}, {ShelfPose::complete(standing(0.02, 0))}}});
  EXPECT_EQ(r.find(0)->matched, 1);
  EXPECT_EQ(r.find(1)->matched, 1);
  EXPECT_DOUBLE_EQ(r.find(1)->pcp(), 100.0);
}

TEST(ShelfPcp, InvalidPredictedJointFailsItsParts) {
  ShelfPose p = ShelfPose::complete(standing());
  p.valid[2] = false;  // R-hip: R upper leg and torso (hip midpoint) become wrong
  const auto ok = correct_parts(ShelfPose::complete(standing()), p);
  EXPECT_FALSE(ok[1]);
  EXPECT_FALSE(ok[9]);
  EXPECT_EQ(std::count(ok.begin(), ok.end(), true), 8);
}

TEST(ShelfPcp, AverageOverPresentActorsOnlyAndActor4Excluded) {
  const ShelfPose a1 = ShelfPose::complete(standing(0, 0), 0);
  const ShelfPose a4 = ShelfPose::complete(standing(3, 0), 3);
  Shelf14 bad = standing(0, 0);
  bad.col(6).x() -= 0.5;  // one wrong part for actor 1: 90
  const auto r = evaluate_shelf_pcp({PcpFrame{{a1, a4}, {ShelfPose::complete(bad)}}});
  EXPECT_DOUBLE_EQ(r.find(0)->pcp(), 90.0);
  EXPECT_DOUBLE_EQ(r.find(3)->pcp(), 0.0);
  EXPECT_DOUBLE_EQ(r.average, 90.0);  // actor 4 (id 3) not in the average, actors 2/3 absent
  EXPECT_TRUE(std::isnan(evaluate_shelf_pcp({PcpFrame{{a4}, {}}}).average));
}

TEST(ShelfPcp, PartGroupsCoverEveryPartOnce) {
  std::array<int, kShelfParts> seen{};
  for (const auto& g : shelf_part_groups())
    for (int p : g.parts) ++seen[p];
  for (int s : seen) EXPECT_EQ(s, 1);
}

// Acceptance: 4DA's own output on the shelf-dev subset, 4DA head rule (shelf-dev README check values).
std::vector<PcpFrame> shelf_dev_frames(const std::filesystem::path& dir) {
  const auto gt = to_shelf14_frames(read_skeleton_text(dir / "gt.txt"));
  const auto pred = to_shelf14_frames(read_skeleton_text(dir / "skel_4da.txt"));
  EXPECT_EQ(gt.size(), pred.size());
  std::vector<PcpFrame> frames(gt.size());
  for (std::size_t f = 0; f < gt.size(); ++f) frames[f] = {gt[f], pred[f]};
  return frames;
}

TEST(ShelfPcpData, FourDAOutputMatchesCheckValues) {
  ES_REQUIRE_DATA(dir, "shelf-dev");
  const auto frames = shelf_dev_frames(dir);
  const auto avg = evaluate_shelf_pcp(frames);
  ASSERT_NE(avg.find(0), nullptr);
  ASSERT_NE(avg.find(2), nullptr);
  EXPECT_EQ(avg.find(1), nullptr);
  EXPECT_EQ(avg.find(0)->frames, 150);
  EXPECT_EQ(avg.find(2)->frames, 78);
  EXPECT_NEAR(avg.find(0)->pcp(), 100.00, 0.01);
  EXPECT_NEAR(avg.find(2)->pcp(), 96.54, 0.01);
  EXPECT_NEAR(avg.average, 98.27, 0.01);

  ShelfPcpOptions strict;
  strict.test = PartTest::kStrict;
  const auto s = evaluate_shelf_pcp(frames, strict);
  EXPECT_NEAR(s.find(0)->pcp(), 97.33, 0.01);
  EXPECT_NEAR(s.find(2)->pcp(), 94.62, 0.01);
  // 4DA's published MPJPE level on Shelf is a few cm; anything far off means a unit/axis error.
  EXPECT_GT(avg.find(0)->mpjpe_mm(), 20.0);
  EXPECT_LT(avg.find(0)->mpjpe_mm(), 120.0);
}

}  // namespace
}  // namespace edgescene::eval
