#include <gtest/gtest.h>

#include <random>

#include "backend/pose3d/tracker.hpp"
#include "fixtures.hpp"

namespace edgescene::pose3d {
namespace {

Person3D at(double x, double y) {
  Person3D p = test::standing_person(x, y);
  p.views = 4;
  return p;
}

TEST(Tracker, IdsPersistThroughACrossing) {
  // Two persons walk towards each other along x at 1.2 m/s, pass 0.5 m apart, and walk on.
  Tracker tracker;
  std::map<int, std::vector<double>> id_x_dir;
  int id_a = -1, id_b = -1;
  for (int f = 0; f < 100; ++f) {
    const Stamp t = from_seconds(f / 30.0);
    const double s = -2.0 + 1.2 * f / 30.0;
    std::vector<Person3D> dets = {at(s, 0.25), at(-s, -0.25)};
    const auto a = tracker.assign(dets, t);
    const auto out = tracker.update(dets, a, t);
    ASSERT_EQ(out.size(), 2u) << "frame " << f;
    for (const auto& p : out) {
      const bool is_a = p.joints[kMidHip].pos.y() > 0;
      int& id = is_a ? id_a : id_b;
      if (id < 0) id = p.id;
      EXPECT_EQ(p.id, id) << "ID switch at frame " << f;
    }
  }
  EXPECT_NE(id_a, id_b);
  EXPECT_EQ(tracker.births(), 2);
}

TEST(Tracker, DeathAfterTimeoutAndRebirth) {
  Tracker tracker;
  auto step = [&](double sec, std::vector<Person3D> d) {
    const auto a = tracker.assign(d, from_seconds(sec));
    return tracker.update(d, a, from_seconds(sec));
  };
  ASSERT_EQ(step(0.0, {at(0, 0)}).size(), 1u);
  EXPECT_TRUE(step(0.5, {}).empty());
  EXPECT_EQ(tracker.tracks().size(), 1u) << "still alive within the timeout";
  EXPECT_TRUE(step(1.2, {}).empty());
  EXPECT_TRUE(tracker.tracks().empty()) << "dead after 1 s unseen";
  const auto out = step(1.3, {at(0, 0)});
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].id, 1);
}

TEST(Tracker, PoorlySupportedNewTrackNeedsConfirmation) {
  Tracker tracker;
  Person3D partial = at(0, 0);
  for (int j = 0; j < 8; ++j) partial.joints[j].conf = 0;  // 11 joints: below instant confirmation
  for (int f = 0; f < 3; ++f) {
    const auto a = tracker.assign({partial}, from_seconds(f / 30.0));
    const auto out = tracker.update({partial}, a, from_seconds(f / 30.0));
    EXPECT_EQ(out.size(), f < 2 ? 0u : 1u) << "frame " << f;
  }
}

Person3D shifted(const Person3D& p, const Eigen::Vector3d& d) {
  Person3D q = p;
  for (auto& j : q.joints) j.pos += d;
  return q;
}

TEST(Tracker, AnUnseenDuplicateIsAbsorbedIntoTheOlderId) {
  // One person split into two estimates 0.21 m apart on average (above the 0.2 m merge distance)
  // makes a second track (without the pelvis gate); when the next single estimate lies between
  // them, the two are one person.
  for (bool merge_unseen : {true, false}) {
    TrackerOptions o;
    o.merge_unseen = merge_unseen;
    o.min_separation = 0;  // the pelvis gate would mark the second estimate a duplicate at once
    Tracker tracker(o);
    auto step = [&](int f, std::vector<Person3D> d) {
      return tracker.update(d, tracker.assign(d, from_seconds(f / 30.0)), from_seconds(f / 30.0));
    };
    ASSERT_EQ(step(0, {at(0, 0)}).size(), 1u);
    ASSERT_EQ(step(1, {at(0, 0), shifted(at(0, 0), {0.21, 0, 0})}).size(), 2u);
    const auto out = step(2, {shifted(at(0, 0), {0.105, 0, 0})});
    ASSERT_EQ(out.size(), 1u);
    if (merge_unseen) {
      EXPECT_EQ(tracker.tracks().size(), 1u);
      EXPECT_EQ(out[0].id, 0) << "the older id goes on";
      EXPECT_NEAR(out[0].joints[kMidHip].pos.x(), 0.105, 1e-9) << "with the state just measured";
      EXPECT_EQ(tracker.births(), 2);
    } else {
      EXPECT_EQ(tracker.tracks().size(), 2u) << "the original keeps the unseen duplicate until its timeout";
    }
  }
}

TEST(Tracker, AnUnseenPersonBesideAnotherIsNotMerged) {
  Tracker tracker;
  auto step = [&](int f, std::vector<Person3D> d) {
    return tracker.update(d, tracker.assign(d, from_seconds(f / 30.0)), from_seconds(f / 30.0));
  };
  const auto first = step(0, {at(0, 0), at(0, 1.0)});
  ASSERT_EQ(first.size(), 2u);
  for (int f = 1; f < 10; ++f) step(f, {at(0, 0)});  // the second person is hidden for 0.3 s
  EXPECT_EQ(tracker.tracks().size(), 2u);
  const auto back = step(10, {at(0, 0), at(0, 1.0)});
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0].id, first[0].id);
  EXPECT_EQ(back[1].id, first[1].id);
}

// The same pelvis, but every joint except the hips 1.5 m off: too far for the joint cost (> 1).
Person3D wild_limbs(const Person3D& p) {
  Person3D q = p;
  for (int j = 0; j < kNumJoints; ++j)
    if (j != kLHip && j != kRHip && j != kMidHip) q.joints[j].pos.x() += 1.5;
  return q;
}

TEST(Tracker, AnEstimateWithWildLimbsKeepsItsTrackByThePelvis) {
  for (double separation : {0.3, 0.0}) {
    TrackerOptions o;
    o.min_separation = separation;
    Tracker tracker(o);
    for (int f = 0; f < 3; ++f) {
      const std::vector<Person3D> d = {at(0, 0)};
      tracker.update(d, tracker.assign(d, from_seconds(f / 30.0)), from_seconds(f / 30.0));
    }
    const std::vector<Person3D> d = {wild_limbs(at(0.05, 0))};
    const auto a = tracker.assign(d, from_seconds(3 / 30.0));
    ASSERT_EQ(a.size(), 1u);
    if (separation > 0) {
      EXPECT_EQ(a[0], 0) << "the pelvis 5 cm from the track's: that person";
      tracker.update(d, a, from_seconds(3 / 30.0));
      EXPECT_EQ(tracker.births(), 1);
    } else {
      EXPECT_EQ(a[0], -1) << "the original: a new track beside the old one";
    }
  }
}

TEST(Tracker, ADuplicateBesideAClaimedDetectionIsMarkedAndIgnored) {
  Tracker tracker;
  for (int f = 0; f < 3; ++f) {
    const std::vector<Person3D> d = {at(0, 0), at(0, 2)};
    tracker.update(d, tracker.assign(d, from_seconds(f / 30.0)), from_seconds(f / 30.0));
  }
  // Frame 3: both persons, plus a second estimate of the first with its pelvis 0.1 m off.
  const std::vector<Person3D> d = {at(0, 0), wild_limbs(at(0.1, 0)), at(0, 2)};
  const auto a = tracker.assign(d, from_seconds(3 / 30.0));
  ASSERT_EQ(a.size(), 3u);
  EXPECT_GE(a[0], 0);
  EXPECT_EQ(a[1], Tracker::kDuplicate);
  EXPECT_GE(a[2], 0);
  const auto out = tracker.update(d, a, from_seconds(3 / 30.0));
  EXPECT_EQ(out.size(), 2u);
  EXPECT_EQ(tracker.births(), 2) << "a duplicate opens no track";
  // Two real people 0.5 m apart are not duplicates.
  const std::vector<Person3D> close = {at(0, 0), wild_limbs(at(0, 0.5)), at(0, 2)};
  for (int k : tracker.assign(close, from_seconds(4 / 30.0))) EXPECT_NE(k, Tracker::kDuplicate);
}

TEST(Tracker, VelocityPredictsConstantMotion) {
  TrackerOptions o;
  o.motion_filter = false;  // the original's mean of the last 3 differences: exact on exact data
  Tracker tracker(o);
  for (int f = 0; f < 10; ++f) {
    std::vector<Person3D> d = {at(0.05 * f, 0)};  // 1.5 m/s at 30 Hz
    tracker.update(d, tracker.assign(d, from_seconds(f / 30.0)), from_seconds(f / 30.0));
  }
  const Person3D pred = tracker.tracks()[0].predict(from_seconds(9 / 30.0 + 0.1), 0);
  EXPECT_NEAR(pred.joints[kMidHip].pos.x(), 0.45 + 0.15, 1e-6);
}

// The motion filter on noisy measurements of a walk at 1.2 m/s: its velocity is closer to the truth
// than the original's mean of 3 differences, and its prior covariance follows the measurement's shape.
TEST(Tracker, MotionFilterEstimatesVelocityAndKeepsTheMeasurementShape) {
  std::mt19937 rng(21);
  std::normal_distribution<double> g;
  const double sx = 0.15, syz = 0.02;  // seen along x (a far viewing direction): 15 cm, across it 2 cm
  Eigen::Matrix3d R = Eigen::Matrix3d::Zero();
  R.diagonal() << sx * sx, syz * syz, syz * syz;
  TrackerOptions off;
  off.motion_filter = false;
  Tracker filtered, differenced(off);
  double err_f = 0, err_d = 0, mean_vx = 0;
  int n = 0;
  for (int f = 0; f < 90; ++f) {
    const Stamp t = from_seconds(f / 30.0);
    Person3D p = at(1.2 * f / 30.0, 0);
    for (auto& j : p.joints) {
      j.pos += Eigen::Vector3d(sx * g(rng), syz * g(rng), syz * g(rng));
      j.cov = R;
    }
    const std::vector<Person3D> d = {p};
    filtered.update(d, filtered.assign(d, t), t);
    differenced.update(d, differenced.assign(d, t), t);
    if (f >= 30) {
      err_f += (filtered.tracks()[0].velocity[kMidHip] - Eigen::Vector3d(1.2, 0, 0)).squaredNorm();
      err_d += (differenced.tracks()[0].velocity[kMidHip] - Eigen::Vector3d(1.2, 0, 0)).squaredNorm();
      mean_vx += filtered.tracks()[0].velocity[kMidHip].x();
      ++n;
    }
  }
  ASSERT_EQ(filtered.tracks().size(), 1u);
  ASSERT_EQ(differenced.tracks().size(), 1u);
  const double rms_f = std::sqrt(err_f / n), rms_d = std::sqrt(err_d / n);
  // Measured: 0.99 against 1.76 m/s (the 15 cm noise along x dominates both).
  EXPECT_LT(rms_f, 0.75 * rms_d) << "filter " << rms_f << " m/s, differences " << rms_d << " m/s";
  EXPECT_NEAR(mean_vx / n, 1.2, 0.3) << "no bias over 2 s";
  const SkeletonPrior prior = filtered.prior(0, from_seconds(90 / 30.0));
  EXPECT_TRUE(prior.motion_covariance);
  EXPECT_FALSE(differenced.prior(0, from_seconds(90 / 30.0)).motion_covariance);
  const Eigen::Matrix3d C = prior.predicted.joints[kMidHip].cov;
  EXPECT_GT(C(0, 0), 4 * C(1, 1)) << "uncertain mostly along the poorly seen axis";
  EXPECT_LT(C(0, 0), sx * sx) << "the track knows more than one measurement";
  EXPECT_GT(C(1, 1), 0.0);
}

}  // namespace
}  // namespace edgescene::pose3d
