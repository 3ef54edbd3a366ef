// Negative evidence against ghosts: how many cameras should see a person, and the pipeline's birth
// rule built on it (backend/pose3d/view_support.hpp, PosePipelineOptions::min_birth_support).
#include <gtest/gtest.h>

#include "backend/pose3d/pose_pipeline.hpp"
#include "backend/pose3d/pose_pipeline_options.hpp"
#include "backend/pose3d/view_support.hpp"
#include "fixtures.hpp"

namespace edgescene::pose3d {
namespace {

TEST(ViewSupport, CountsTheCamerasWhoseImageThePersonFallsIn) {
  const Rig rig = test::ring_rig(8);
  Person3D p = test::standing_person(0, 0);
  EXPECT_EQ(cameras_in_view(p, rig), 8);
  p.joints[kMidHip].conf = 0;  // the mean of the other joints stands in
  EXPECT_EQ(cameras_in_view(p, rig), 8);
  // 30 m out along +x: behind cam0 (at (4, 0), looking at the centre), ahead of cam4 (at (−4, 0)).
  const Person3D far = test::standing_person(30, 0);
  Rig cam0, cam4;
  cam0.cameras = {rig.cameras[0]};
  cam4.cameras = {rig.cameras[4]};
  EXPECT_EQ(cameras_in_view(far, cam0), 0);
  EXPECT_EQ(cameras_in_view(far, cam4), 1);  // 34 m away at f = 800 px: 40 px tall
  EXPECT_EQ(cameras_in_view(far, cam4, 45), 0) << "too small there for a detector to find";
  Person3D none = p;
  for (auto& j : none.joints) j.conf = 0;
  EXPECT_EQ(cameras_in_view(none, rig), 0);
}

/// Runs frames [first, last) in which `person` is detected by cameras [0, seen_by) of an 8-camera ring
/// only; returns the fused persons of each frame.
std::vector<std::vector<Person3D>> run(PosePipeline& pipeline, const Rig& rig, int first, int last, int seen_by) {
  std::vector<std::vector<Person3D>> out;
  for (int f = first; f < last; ++f) {
    FrameSet set;
    set.stamp = from_seconds(f / 30.0);
    for (int c = 0; c < static_cast<int>(rig.size()); ++c) {
      PoseView v = test::project_view(rig.cameras[c], {test::standing_person(0, 0)}, set.stamp);
      if (c >= seen_by) v.persons.clear();
      set.views.push_back(v);
    }
    out.push_back(pipeline.process(set).fused.persons);
  }
  return out;
}

TEST(PosePipeline, APersonSeenByFewOfTheCamerasInViewIsNotBornButATrackKeepsIt) {
  const Rig rig = test::ring_rig(8);
  {
    // Seen by 2 of the 8 cameras it stands in front of: a ghost's signature, never born.
    PosePipeline pipeline(rig);
    for (const auto& persons : run(pipeline, rig, 0, 6, 2)) EXPECT_TRUE(persons.empty());
  }
  {
    PosePipelineOptions o;
    o.min_birth_support = 0;  // off: the original's rule (born, confirmed after 3 observations)
    PosePipeline pipeline(rig, o);
    const auto frames = run(pipeline, rig, 0, 6, 2);
    EXPECT_TRUE(frames[1].empty());
    EXPECT_EQ(frames[5].size(), 1u);
  }
  {
    // Tracked first by all 8, then hidden from 6 of them: the track goes on under its id.
    PosePipeline pipeline(rig);
    const auto seen = run(pipeline, rig, 0, 5, 8);
    ASSERT_EQ(seen.back().size(), 1u);
    for (const auto& persons : run(pipeline, rig, 5, 10, 2)) {
      ASSERT_EQ(persons.size(), 1u);
      EXPECT_EQ(persons[0].id, seen.back()[0].id);
    }
  }
}

}  // namespace
}  // namespace edgescene::pose3d
