#include <gtest/gtest.h>

#include "backend/pose3d/pose_pipeline.hpp"
#include "backend/pose3d/pose_pipeline_options.hpp"
#include "fixtures.hpp"

namespace edgescene::pose3d {
namespace {

TEST(PosePipeline, TracksWalkersThroughSyncWithStableIdsAndFeedback) {
  const Rig rig = test::ring_rig(6);
  PosePipeline pipeline(rig);
  std::mt19937 rng(11);
  std::normal_distribution<double> jitter(0, 2e6);  // 2 ms stamp jitter
  int results = 0;
  std::map<int, int> first_id_of_walker;
  double err_sum = 0;
  int err_n = 0;
  for (int f = 0; f < 90; ++f) {
    const double t = f / 30.0;
    const std::vector<Person3D> truth = {test::standing_person(-1.5 + 1.0 * t, 0.8),
                                         test::standing_person(1.2, -1.0 + 0.8 * t, 1.5)};
    for (const auto& cam : rig.cameras) {
      PoseView v = test::project_view(cam, truth, from_seconds(t) + static_cast<Stamp>(jitter(rng)), 1.5, &rng);
      auto r = pipeline.push(v);
      if (!r) continue;
      ++results;
      ASSERT_EQ(r->feedback.size(), rig.size());
      if (f < 5) continue;
      ASSERT_EQ(r->fused.persons.size(), 2u) << "frame " << f;
      for (const auto& p : r->fused.persons) {
        const int w = p.mean_distance(truth[0]) < p.mean_distance(truth[1]) ? 0 : 1;
        if (!first_id_of_walker.count(w)) first_id_of_walker[w] = p.id;
        EXPECT_EQ(p.id, first_id_of_walker[w]) << "ID switch, frame " << f;
        err_sum += p.mean_distance(truth[w]);
        ++err_n;
      }
      // Feedback for every camera carries both persons.
      for (const auto& fb : r->feedback) EXPECT_EQ(fb.persons.size(), 2u);
    }
  }
  EXPECT_GE(results, 85);
  ASSERT_GT(err_n, 0);
  EXPECT_LT(err_sum / err_n, 0.03) << "mean joint error (m)";
  EXPECT_EQ(pipeline.tracks_born(), 2);
}

TEST(PosePipeline, UnknownCameraIsRejectedNotFatal) {
  PosePipeline pipeline(test::ring_rig(3));
  PoseView v;
  v.camera_id = "nope";
  EXPECT_FALSE(pipeline.push(v));
  EXPECT_EQ(pipeline.rejected_views(), 1);
  FrameSet empty;
  empty.views.resize(3);
  const auto r = pipeline.process(empty);
  EXPECT_TRUE(r.fused.persons.empty());
}

TEST(PosePipeline, PredictionUsesReportedDelay) {
  const Rig rig = test::ring_rig(4);
  PosePipeline pipeline(rig);
  PoseFrameResult last;
  for (int f = 0; f < 20; ++f) {
    const double t = f / 30.0;
    FrameSet set;
    set.stamp = from_seconds(t);
    for (const auto& cam : rig.cameras) {
      set.views.push_back(test::project_view(cam, {test::standing_person(1.5 * t, 0)}, set.stamp));
      set.views.back().feedback_delay = 0.2;
    }
    last = pipeline.process(set);
  }
  ASSERT_EQ(last.predicted.persons.size(), 1u);
  const double dx = last.predicted.persons[0].joints[kMidHip].pos.x() - last.fused.persons[0].joints[kMidHip].pos.x();
  EXPECT_NEAR(dx, 1.5 * 0.2, 0.03);
  EXPECT_NEAR(pipeline.camera_delays()[0], 0.2, 1e-12);
}

// Deferred occlusion: the flags come from refresh_occlusion() after the previous frame set, one frame
// set old; a standing person gets the same flags as with the synchronous query, and nothing is flagged
// before the first refresh.
TEST(PosePipeline, DeferredOcclusionFlagsEqualTheSynchronousOnesOneFrameLater) {
  const Rig rig = test::ring_rig(4);
  PosePipelineOptions deferred_options;
  deferred_options.deferred_occlusion = true;
  PosePipeline sync(rig), deferred(rig, deferred_options);
  int queries = 0;
  // "Occluded": everything below the knees' height, as a table would hide it.
  const OcclusionQuery below_knees = [&](const Eigen::Vector3d&, const Eigen::Vector3d& j) {
    ++queries;
    return j.z() < 0.4;
  };
  sync.set_occlusion_query(below_knees);
  deferred.set_occlusion_query(below_knees);
  EXPECT_EQ(PosePipeline(rig).refresh_occlusion(), 0.0) << "off by default";
  int compared = 0;
  for (int f = 0; f < 12; ++f) {
    FrameSet set;
    set.stamp = from_seconds(f / 30.0);
    for (const auto& cam : rig.cameras)
      set.views.push_back(test::project_view(cam, {test::standing_person(0, 0)}, set.stamp));
    const PoseFrameResult a = sync.process(set);
    const int before = queries;
    const PoseFrameResult b = deferred.process(set);
    EXPECT_EQ(queries, before) << "no ray casts on the deferred pipeline's critical path";
    ASSERT_EQ(a.feedback.size(), b.feedback.size());
    for (std::size_t c = 0; c < a.feedback.size(); ++c) {
      ASSERT_EQ(a.feedback[c].persons.size(), b.feedback[c].persons.size());
      for (std::size_t p = 0; p < a.feedback[c].persons.size(); ++p)
        for (int j = 0; j < kNumJoints; ++j) {
          const FeedbackJoint &x = a.feedback[c].persons[p].joints[j], &y = b.feedback[c].persons[p].joints[j];
          ASSERT_EQ(x.valid(), y.valid());
          if (!x.valid()) continue;
          if (f == 0 || a.feedback[c].persons.empty()) {
            EXPECT_FALSE(y.occluded) << "nothing known before the first refresh";
          } else {
            EXPECT_EQ(x.occluded, y.occluded) << "camera " << c << " joint " << j << " frame " << f;
            compared += x.occluded;
          }
        }
    }
    deferred.refresh_occlusion();
    EXPECT_GT(queries, before) << "the refresh casts the rays";
  }
  EXPECT_GT(compared, 20) << "ankles flagged in the later frames";
  // A caller that never calls refresh_occlusion() still gets the flags, one frame set old.
  PosePipeline forgetful(rig, deferred_options);
  forgetful.set_occlusion_query(below_knees);
  int flagged = 0;
  for (int f = 0; f < 3; ++f) {
    FrameSet set;
    set.stamp = from_seconds(f / 30.0);
    for (const auto& cam : rig.cameras)
      set.views.push_back(test::project_view(cam, {test::standing_person(0, 0)}, set.stamp));
    for (const Feedback& fb : forgetful.process(set).feedback)
      for (const FeedbackPerson& p : fb.persons) (f == 0 ? compared : flagged) += p.num_occluded();
  }
  EXPECT_GT(flagged, 8);
}

}  // namespace
}  // namespace edgescene::pose3d
