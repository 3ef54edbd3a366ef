#include <gtest/gtest.h>

#include <cmath>

#include "eval/metrics/shelf_fixture.hpp"
#include "eval/metrics/shelf_segments.hpp"

namespace edgescene::eval {
namespace {

using edgescene::test::standing;

int segment(const char* name) {
  for (int k = 0; k < kShelfSegments; ++k)
    if (std::string(shelf_segments()[k].name) == name) return k;
  return -1;
}

TEST(ShelfSegments, MediansOfOursAndTheGroundTruthPerActor) {
  const ShelfPose gt = ShelfPose::complete(standing(), 4);
  // Shoulders 4 cm wider in three frames, 1 cm wider in one, 20 cm (an outlier) in one: median 4 cm.
  std::vector<PcpFrame> frames;
  for (const double wider : {0.04, 0.01, 0.04, 0.20, 0.04}) {
    ShelfPose p = ShelfPose::complete(standing(), 0);
    p.joints(0, 8) -= wider / 2;
    p.joints(0, 9) += wider / 2;
    frames.push_back({{gt}, {p}});
  }
  const auto r = shelf_segment_lengths(frames);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].id, 4);
  const SegmentLength& sw = r[0].segments[segment("shoulder_width")];
  EXPECT_EQ(sw.frames, 5);
  EXPECT_NEAR(sw.ours_m, 0.44, 1e-12);
  EXPECT_NEAR(sw.gt_m, 0.40, 1e-12);
  const SegmentLength& shank = r[0].segments[segment("l_shank")];
  EXPECT_NEAR(shank.ours_m, 0.45, 1e-12);
  EXPECT_NEAR(shank.gt_m, 0.45, 1e-12);
}

TEST(ShelfSegments, MissingJointsAndUnmatchedFramesAreLeftOut) {
  const ShelfPose gt = ShelfPose::complete(standing(), 0);
  ShelfPose no_wrist = ShelfPose::complete(standing(), 0);
  no_wrist.valid[6] = false;
  const std::vector<PcpFrame> frames = {{{gt}, {no_wrist}}, {{gt}, {}}};
  const auto r = shelf_segment_lengths(frames);
  ASSERT_EQ(r.size(), 1u);
  const SegmentLength& forearm = r[0].segments[segment("r_forearm")];
  EXPECT_EQ(forearm.frames, 0);
  EXPECT_TRUE(std::isnan(forearm.ours_m));
  EXPECT_TRUE(std::isnan(forearm.gt_m));
  EXPECT_EQ(r[0].segments[segment("l_forearm")].frames, 1);  // the frame without predictions adds none
}

}  // namespace
}  // namespace edgescene::eval
