#include <gtest/gtest.h>

#include <map>
#include <set>

#include "backend/pose3d/association.hpp"
#include "fixtures.hpp"

namespace edgescene::pose3d {
namespace {

std::vector<PreparedView> prepare_all(const Rig& rig, const std::vector<PoseView>& views) {
  std::vector<PreparedView> out;
  for (std::size_t c = 0; c < views.size(); ++c) out.push_back(prepare_view(views[c], rig.cameras[c], int(c)));
  return out;
}

// Every hypothesis with ≥ 2 views must hold detections of one true person only, and every person
// must end up in exactly one multi-view hypothesis covering all views that see it.
void expect_correct(const std::vector<Hypothesis>& hyps, const std::vector<PreparedView>& views,
                    const std::vector<std::vector<int>>& truth, int persons) {
  std::map<int, int> hyp_of_person;
  for (std::size_t h = 0; h < hyps.size(); ++h) {
    if (hyps[h].observations.size() < 2) continue;
    std::set<int> ids;
    for (auto [v, p] : hyps[h].observations) ids.insert(truth[v][views[v].persons[p].source_index]);
    ASSERT_EQ(ids.size(), 1u) << "hypothesis " << h << " mixes persons";
    const int id = *ids.begin();
    EXPECT_FALSE(hyp_of_person.count(id)) << "person " << id << " split";
    hyp_of_person[id] = static_cast<int>(h);
    EXPECT_EQ(hyps[h].observations.size(), views.size()) << "person " << id << " missed a view";
  }
  EXPECT_EQ(static_cast<int>(hyp_of_person.size()), persons);
}

TEST(Association, SeparatesPersonsStandingCloseTogether) {
  const Rig rig = test::ring_rig(5);
  std::mt19937 rng(3);
  const std::vector<Person3D> persons = {test::standing_person(0, 0), test::standing_person(0.7, 0.1, 1.0),
                                         test::standing_person(-0.6, 0.5, 2.0), test::standing_person(0.3, -0.9)};
  std::vector<PoseView> views;
  std::vector<std::vector<int>> truth;
  for (const auto& cam : rig.cameras) {
    views.push_back(test::project_view(cam, persons, 0, 2.0, &rng));
    truth.push_back({0, 1, 2, 3});
  }
  const auto prepared = prepare_all(rig, views);
  const EpipolarGeometry g(rig);
  expect_correct(associate(prepared, g), prepared, truth, 4);
}

// More views than the compared observations (3): the best-scored ones change as views are added,
// and with tied scores association falls back to sorting them again; both group every person.
TEST(Association, ComparedObservationsFollowScoresAndTies) {
  const Rig rig = test::ring_rig(8);
  std::mt19937 rng(5);
  const std::vector<Person3D> persons = {test::standing_person(0, 0), test::standing_person(0.9, 0.2, 1.0),
                                         test::standing_person(-0.8, 0.6, 2.0)};
  std::vector<PoseView> views;
  std::vector<std::vector<int>> truth;
  for (const auto& cam : rig.cameras) {
    views.push_back(test::project_view(cam, persons, 0, 2.0, &rng));
    truth.push_back({0, 1, 2});
  }
  auto rising = prepare_all(rig, views), tied = rising;
  for (std::size_t v = 0; v < rising.size(); ++v)
    for (std::size_t p = 0; p < rising[v].persons.size(); ++p) {
      rising[v].persons[p].score = 0.1 + 0.1 * static_cast<double>(v) + 0.01 * static_cast<double>(p);
      tied[v].persons[p].score = 0.5;
    }
  const EpipolarGeometry g(rig);
  const auto a = associate(rising, g), b = associate(tied, g);
  expect_correct(a, rising, truth, 3);
  expect_correct(b, tied, truth, 3);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t h = 0; h < a.size(); ++h) EXPECT_EQ(a[h].observations, b[h].observations);
}

TEST(Association, PersonsOnOneEpipolarLineAreSeparatedByDepth) {
  // Two cameras; the second person stands behind the first along camera 0's ray, so in camera 1 both
  // lie near the same epipolar lines. Depth from camera 0 breaks the tie.
  Rig rig = test::ring_rig(2, 4.0, 1.0);
  const Camera& c0 = rig.cameras[0];
  const Eigen::Vector3d dir = (Eigen::Vector3d(0, 0, 1.0) - c0.center()).normalized();
  Person3D a = test::standing_person(0, 0);
  Person3D b = a;
  for (auto& j : b.joints) j.pos += 1.6 * Eigen::Vector3d(dir.x(), dir.y(), 0);
  std::vector<PoseView> views = {test::project_view(rig.cameras[0], {a, b}, 0),
                                 test::project_view(rig.cameras[1], {b, a}, 0)};
  ASSERT_EQ(views[0].persons.size(), 2u);
  ASSERT_EQ(views[1].persons.size(), 2u);
  // Camera 0 reports depth for its keypoints.
  for (int p = 0; p < 2; ++p)
    for (int j = 0; j < kNumCocoJoints; ++j) {
      auto& k = views[0].persons[p].keypoints[j];
      if (!k.valid()) continue;
      k.depth = c0.to_camera((p == 0 ? a : b).joints[j].pos).z();
      k.depth_sigma = 0.15;
    }
  const std::vector<std::vector<int>> truth = {{0, 1}, {1, 0}};
  const EpipolarGeometry g(rig);
  const auto prepared = prepare_all(rig, views);
  AssociationOptions with_depth;
  expect_correct(associate(prepared, g, with_depth), prepared, truth, 2);
  // The depth factor makes the wrong pairing expensive: compare both costs directly.
  Hypothesis h0{{{0, 0}}};
  bool veto = false;
  const double right = association_cost(h0, prepared, 1, 1, g, with_depth, &veto);
  const double wrong = association_cost(h0, prepared, 1, 0, g, with_depth, &veto);
  AssociationOptions no_depth;
  no_depth.use_depth = false;
  const double wrong_plain = association_cost(h0, prepared, 1, 0, g, no_depth, &veto);
  EXPECT_LT(right, 0.01);
  EXPECT_LT(wrong_plain, with_depth.max_epipolar) << "without depth the wrong pairing looks feasible";
  EXPECT_GT(wrong, with_depth.max_epipolar) << "depth must rule the inconsistent pairing out";
}

TEST(Association, FalseDetectionStaysSingleView) {
  const Rig rig = test::ring_rig(4);
  std::vector<PoseView> views;
  for (const auto& cam : rig.cameras) views.push_back(test::project_view(cam, {test::standing_person(0, 0)}, 0));
  // A ghost in camera 2 only: a person seen nowhere else.
  const PoseView ghost = test::project_view(rig.cameras[2], {test::standing_person(2.5, 2.0)}, 0);
  views[2].persons.push_back(ghost.persons.at(0));
  const auto prepared = prepare_all(rig, views);
  const auto hyps = associate(prepared, EpipolarGeometry(rig));
  int multi = 0, single = 0;
  for (const auto& h : hyps) (h.observations.size() >= 2 ? multi : single)++;
  EXPECT_EQ(multi, 1);
  EXPECT_EQ(single, 1);
}

TEST(Association, EmptyAndNaNInputsAreHandled) {
  const Rig rig = test::ring_rig(3);
  std::vector<PoseView> views(3);
  for (int c = 0; c < 3; ++c) views[c].camera_id = rig.cameras[c].id;
  EXPECT_TRUE(associate(prepare_all(rig, views), EpipolarGeometry(rig)).empty());
  views[0] = test::project_view(rig.cameras[0], {test::standing_person(0, 0)}, 0);
  for (auto& k : views[0].persons[0].keypoints) k.px.x() = std::nan("");
  const auto prepared = prepare_all(rig, views);
  EXPECT_TRUE(prepared[0].persons.empty()) << "all-NaN detection must be dropped";
}

}  // namespace
}  // namespace edgescene::pose3d
