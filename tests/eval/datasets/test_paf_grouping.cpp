#include <gtest/gtest.h>

#include <cmath>

#include "core/calibration_import.hpp"
#include "eval/datasets/paf_grouping.hpp"
#include "eval/datasets/shelf_gt.hpp"
#include "eval/metrics/reprojection.hpp"
#include "test_data.hpp"

namespace edgescene::eval {
namespace {

// Builds one view's candidates; PAF matrices are sized by finish() and default to 0.
class ViewBuilder {
 public:
  int add(int joint, double u, double v, double score = 0.9) {
    JointCandidate c;
    c.px = {u, v};
    c.xy = {u / 1031.0, v / 775.0};
    c.score = score;
    view_.joints[joint].push_back(c);
    return static_cast<int>(view_.joints[joint].size()) - 1;
  }
  void paf(int ja, int ca, int jb, int cb, double s) { links_.push_back({ja, ca, jb, cb, s}); }
  Body25Candidates finish() const {
    Body25Candidates v = view_;
    for (int p = 0; p < kBody25Pafs; ++p) {
      const auto [a, b] = body25_paf_pairs()[p];
      v.paf[p] = Eigen::MatrixXd::Zero(v.joints[a].size(), v.joints[b].size());
    }
    for (const auto& l : links_) {
      int p = 0;
      while (body25_paf_pairs()[p] != std::make_pair(l.ja, l.jb)) ++p;
      v.paf[p](l.ca, l.cb) = l.s;
    }
    return v;
  }

 private:
  struct Link {
    int ja, ca, jb, cb;
    double s;
  };
  Body25Candidates view_;
  std::vector<Link> links_;
};

// A full BODY_25 person at horizontal offset x0: candidate ids per joint returned in `ids`.
std::array<int, 25> add_person(ViewBuilder& b, double x0, double paf = 0.8, bool link_neck_nose = true) {
  std::array<int, 25> ids{};
  for (int j = 0; j < kBody25Joints; ++j) ids[j] = b.add(j, x0 + 3.0 * j, 100 + 10.0 * j, 0.5 + 0.01 * j);
  for (const auto& [a, c] : body25_paf_pairs()) {
    if (!link_neck_nose && a == 1 && c == 0) continue;
    b.paf(a, ids[a], c, ids[c], paf);
  }
  return ids;
}

TEST(PafGrouping, TwoSeparatePeopleAreRecoveredExactly) {
  ViewBuilder b;
  // Interleave the candidates so that candidate order says nothing about identity.
  std::array<int, 25> p0{}, p1{};
  for (int j = 0; j < kBody25Joints; ++j) {
    if (j % 2) {
      p1[j] = b.add(j, 600 + 3.0 * j, 100 + 10.0 * j, 0.6);
      p0[j] = b.add(j, 100 + 3.0 * j, 100 + 10.0 * j, 0.7);
    } else {
      p0[j] = b.add(j, 100 + 3.0 * j, 100 + 10.0 * j, 0.7);
      p1[j] = b.add(j, 600 + 3.0 * j, 100 + 10.0 * j, 0.6);
    }
  }
  for (const auto& [a, c] : body25_paf_pairs()) {
    b.paf(a, p0[a], c, p0[c], 0.9);
    b.paf(a, p1[a], c, p1[c], 0.8);
    b.paf(a, p0[a], c, p1[c], 0.2);  // weaker cross-person evidence: must lose
    b.paf(a, p1[a], c, p0[c], 0.3);
  }
  const Body25Candidates view = b.finish();
  const auto grouped = group_body25(view);
  ASSERT_EQ(grouped.size(), 2u);
  for (const auto& g : grouped) {
    EXPECT_EQ(g.count(), 25);
    const bool first = g.candidate[0] == p0[0];
    for (int j = 0; j < kBody25Joints; ++j) EXPECT_EQ(g.candidate[j], first ? p0[j] : p1[j]) << j;
  }
  // Person2D: feet dropped (19 joints kept), conf = candidate score, σ = 3 px / conf.
  const auto persons = group_persons(view);
  ASSERT_EQ(persons.size(), 2u);
  for (const auto& p : persons) {
    EXPECT_EQ(p.num_valid(), kNumJoints);
    const bool left = p.keypoints[kNose].px.x() < 300;
    const double conf = left ? 0.7 : 0.6;
    EXPECT_DOUBLE_EQ(p.keypoints[kNeck].conf, conf);
    EXPECT_NEAR(p.keypoints[kLWrist].cov(0, 0), std::pow(3.0 / conf, 2), 1e-9);
    EXPECT_DOUBLE_EQ(p.keypoints[kLWrist].cov(0, 1), 0.0);
    EXPECT_DOUBLE_EQ(p.keypoints[kRAnkle].px.x(), (left ? 100 : 600) + 3.0 * 11);  // BODY_25 11 = R-ankle
    EXPECT_DOUBLE_EQ(p.keypoints[kMidHip].px.y(), 100 + 10.0 * 8);
    EXPECT_DOUBLE_EQ(p.score, conf);
    EXPECT_DOUBLE_EQ(p.box[0], (left ? 100 : 600) + 0.0);
  }
}

TEST(PafGrouping, CrossingLimbsFollowThePafNotTheDistance) {
  // Crossed forearms: each R-wrist (BODY_25 4) is drawn next to the other person's elbow, and a
  // weaker PAF links each elbow to the nearby (wrong) wrist; the stronger PAF must win.
  ViewBuilder x;
  std::array<int, 25> ia{}, ic{};
  for (int j = 0; j < kBody25Joints; ++j) {
    const double du = j == 4 ? 300 : 0;  // wrists swapped sides
    ia[j] = x.add(j, 100 + 3.0 * j + du, 100 + 10.0 * j);
    ic[j] = x.add(j, 400 + 3.0 * j - du, 100 + 10.0 * j);
  }
  for (const auto& [ja, jb] : body25_paf_pairs()) {
    x.paf(ja, ia[ja], jb, ia[jb], 0.8);
    x.paf(ja, ic[ja], jb, ic[jb], 0.7);
  }
  x.paf(3, ia[3], 4, ic[4], 0.6);
  x.paf(3, ic[3], 4, ia[4], 0.6);
  const auto persons = group_persons(x.finish());
  ASSERT_EQ(persons.size(), 2u);
  for (const auto& p : persons) {
    const bool first = p.keypoints[kNose].px.x() < 250;
    // The wrist of the person at 100 lies at 412, next to the other person's elbow at 409.
    EXPECT_NEAR(p.keypoints[kRWrist].px.x(), first ? 412 : 112, 1e-9);
  }
}

TEST(PafGrouping, PairsAreAcceptedGreedilyByScore) {
  // Neck–R-shoulder with scores [[0.9, 0.8], [0.7, 0.1]]: greedy takes (0,0) then (1,1), not the
  // better total (0,1)+(1,0); with threshold 0.2, (1,1) is rejected and shoulder 1 stays alone.
  ViewBuilder b;
  const int n0 = b.add(1, 100, 100), n1 = b.add(1, 300, 100);
  const int s0 = b.add(2, 90, 110), s1 = b.add(2, 290, 110);
  const int e0 = b.add(3, 80, 150), e1 = b.add(3, 280, 150);
  b.paf(1, n0, 2, s0, 0.9);
  b.paf(1, n0, 2, s1, 0.8);
  b.paf(1, n1, 2, s0, 0.7);
  b.paf(1, n1, 2, s1, 0.1);
  b.paf(2, s0, 3, e0, 0.9);
  b.paf(2, s1, 3, e1, 0.9);
  const Body25Candidates view = b.finish();
  auto grouped = group_body25(view);
  ASSERT_EQ(grouped.size(), 2u);
  for (const auto& g : grouped) EXPECT_EQ(g.candidate[2], g.candidate[1]);  // n0–s0, n1–s1

  PafGroupingOptions strict;
  strict.paf_threshold = 0.2;
  grouped = group_body25(view, strict);
  // n0–s0–e0 survives; n1 has no shoulder, s1–e1 is a 2-joint person: both below min_joints 3.
  ASSERT_EQ(grouped.size(), 1u);
  EXPECT_EQ(grouped[0].candidate[1], n0);
  EXPECT_EQ(grouped[0].count(), 3);
}

TEST(PafGrouping, RedundantShoulderEarLimbMergesAHeadOnlyPerson) {
  ViewBuilder b;
  const auto ids = add_person(b, 100, 0.8, /*link_neck_nose=*/false);
  // Without the neck–nose link the face (nose, eyes, ears) forms its own person...
  Body25Candidates view = b.finish();
  int p = 0;
  while (body25_paf_pairs()[p] != std::make_pair(2, 17)) ++p;
  const double shoulder_ear = view.paf[p](ids[2], ids[17]);
  int q = 0;
  while (body25_paf_pairs()[q] != std::make_pair(5, 18)) ++q;
  view.paf[p].setZero();
  view.paf[q].setZero();
  auto grouped = group_body25(view);
  ASSERT_EQ(grouped.size(), 2u);
  const int face = grouped[0].candidate[1] < 0 ? 0 : 1;
  EXPECT_EQ(grouped[face].count(), 5);  // nose, eyes, ears
  EXPECT_EQ(grouped[1 - face].count(), 20);
  // ...and the redundant shoulder–ear limb joins the two disjoint persons.
  view.paf[p](ids[2], ids[17]) = shoulder_ear;
  grouped = group_body25(view);
  ASSERT_EQ(grouped.size(), 1u);
  EXPECT_EQ(grouped[0].count(), 25);
  for (int j = 0; j < kBody25Joints; ++j) EXPECT_EQ(grouped[0].candidate[j], ids[j]);
}

TEST(PafGrouping, RedundantLimbNeverReassignsOrCreates) {
  ViewBuilder b;
  const auto ids = add_person(b, 100);
  const int stray_ear = b.add(17, 500, 500);  // a second R-ear candidate elsewhere
  const int lone_shoulder = b.add(2, 800, 100);
  const int lone_ear = b.add(17, 810, 60);
  b.paf(2, ids[2], 17, stray_ear, 0.95);  // stronger than the true shoulder–ear link
  b.paf(2, lone_shoulder, 17, lone_ear, 0.9);
  const auto grouped = group_body25(b.finish());
  ASSERT_EQ(grouped.size(), 1u);
  EXPECT_EQ(grouped[0].candidate[17], ids[17]);  // kept the eye–ear ear
}

TEST(PafGrouping, DropRulesAndPafPower) {
  ViewBuilder b;
  add_person(b, 100, 0.8);
  // A 3-joint fragment with weak scores: neck–R-shoulder–R-elbow.
  const int n = b.add(1, 600, 100, 0.1), s = b.add(2, 590, 110, 0.1), e = b.add(3, 580, 150, 0.1);
  b.paf(1, n, 2, s, 0.1);
  b.paf(2, s, 3, e, 0.1);
  const Body25Candidates view = b.finish();
  // Fragment score (0.3 + 0.2) / 3 ≈ 0.17 < 0.4: dropped by default.
  EXPECT_EQ(group_body25(view).size(), 1u);
  PafGroupingOptions keep;
  keep.min_mean_score = 0;
  EXPECT_EQ(group_body25(view, keep).size(), 2u);
  keep.min_joints = 4;
  EXPECT_EQ(group_body25(view, keep).size(), 1u);
  // 4DA's 0.2 power with the threshold mapped accordingly: same pairs, higher person scores.
  PafGroupingOptions raw, powered;
  powered.paf_power = 0.2;
  powered.paf_threshold = std::pow(raw.paf_threshold, 0.2);
  raw.min_mean_score = powered.min_mean_score = 0;
  const auto gr = group_body25(view, raw), gp = group_body25(view, powered);
  ASSERT_EQ(gr.size(), gp.size());
  for (std::size_t i = 0; i < gr.size(); ++i) {
    EXPECT_EQ(gr[i].candidate, gp[i].candidate);
    EXPECT_GT(gp[i].score, gr[i].score);
  }
  // The fragment passes 0.4 once powered: (0.3 + 2·0.1^0.2) / 3 ≈ 0.52.
  powered.min_mean_score = 0.4;
  EXPECT_EQ(group_body25(view, powered).size(), 2u);
}

TEST(PafGrouping, EmptyViewGivesNoPersons) { EXPECT_TRUE(group_persons(ViewBuilder().finish()).empty()); }

// Real data: group every shelf-dev view and check the persons against the GT projected into it.
TEST(PafGroupingData, ShelfDevPersonsAgreeWithProjectedGroundTruth) {
  ES_REQUIRE_DATA(dir, "shelf-dev");
  const Rig rig = import_4da(dir / "calibration.json");
  ASSERT_EQ(rig.size(), 5u);
  const auto frames = read_fourda_shelf(dir, rig);
  ASSERT_EQ(frames.size(), 150u);
  const SkeletonSequence gt = read_skeleton_text(dir / "gt.txt");

  long views = 0, nonempty = 0, persons = 0, joints = 0;
  ReprojectionStats stats;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    ASSERT_EQ(frames[f].size(), 5u);
    std::vector<Person3D> truth;
    for (const auto& body : gt.frames[f].bodies) {
      Person3D p;
      p.id = body.id;
      for (int i = 0; i < 12; ++i) {
        p.joints[shelf14_body_from_joint()[i]].pos = body.joints.col(i);
        p.joints[shelf14_body_from_joint()[i]].conf = 1;
      }
      truth.push_back(p);
    }
    for (std::size_t c = 0; c < 5; ++c) {
      const PoseView& v = frames[f][c];
      EXPECT_EQ(v.camera_id, rig.cameras[c].id);
      EXPECT_EQ(v.stamp, static_cast<Stamp>(f) * 40'000'000);
      ++views;
      nonempty += !v.persons.empty();
      for (const auto& p : v.persons) {
        ++persons;
        joints += p.num_valid();
        EXPECT_GE(p.num_valid(), 3);
        EXPECT_GT(p.score, 0.0);
        EXPECT_LE(p.box[2], 1031.0);
      }
    }
    ReprojectionOptions ro;
    ro.gate_px = 40;
    stats.add(reprojection_error(rig, frames[f], truth, ro));
  }
  // Measured: every view has persons; 2.4 persons per view (Shelf shows 4 actors, the GT covers
  // 1–2 of them here), 14.7 joints per person.
  EXPECT_GE(nonempty, views * 95 / 100);
  EXPECT_GT(static_cast<double>(persons) / views, 1.5);
  EXPECT_LT(static_cast<double>(persons) / views, 4.0);
  EXPECT_GT(static_cast<double>(joints) / persons, 10.0);
  // Of the 228 GT person-frames × 5 views, measured 1082 have a grouped person within 40 px mean
  // (occlusions in the Shelf views explain the rest), at a mean body-joint distance of 15.0 px
  // (the GT's hip and shoulder definitions differ from OpenPose's).
  EXPECT_GT(stats.associated, 228 * 5 * 85 / 100);
  EXPECT_LT(stats.avg_px(), 20.0);
  EXPECT_LT(stats.mean_px(JointClass::kAnkles), 20.0);
}

}  // namespace
}  // namespace edgescene::eval
