#include <gtest/gtest.h>

#include "sim/people.hpp"

namespace edgescene::sim {
namespace {

TEST(People, StayInTheHallKeepTheirLimbsAndNeverJump) {
  const HallScene scene = default_hall();
  PeopleOptions o;
  o.duration_s = 40;
  const People people(scene, o);
  ASSERT_EQ(people.size(), 8);
  std::vector<int> sat(people.size(), 0);
  for (int i = 0; i < people.size(); ++i) {
    Person3D prev = people.pose(i, 0);
    for (double t = 1 / 30.0; t < 40; t += 1 / 30.0) {
      const Person3D p = people.pose(i, t);
      for (int j = 0; j < kNumJoints; ++j) {
        const Eigen::Vector3d& x = p.joints[j].pos;
        EXPECT_TRUE(x.x() > 0.3 && x.x() < 11.7 && x.y() > 0.3 && x.y() < 21.7) << "person " << i << " t " << t;
        EXPECT_GT(x.z(), 0.0);
        EXPECT_LT((x - prev.joints[j].pos).norm(), 0.2) << joint_name(j) << " jumps, person " << i << " t " << t;
      }
      // Limbs keep (about) their lengths in every activity; blends shorten them a little.
      for (const Bone& b : bone_priors())
        if (b.a != kREye && b.a != kLEye && b.b != kREye && b.b != kLEye) {
          EXPECT_NEAR((p.joints[b.a].pos - p.joints[b.b].pos).norm(), b.length * people.scale(i), 0.1 * b.length + 0.03)
              << joint_name(b.a) << "-" << joint_name(b.b) << " person " << i << " t " << t;
        }
      if (people.activity(i, t) == Activity::kSit) {
        ++sat[i];
        EXPECT_NEAR(p.joints[kMidHip].pos.z(), 0.45 + 0.09 * people.scale(i), 1e-6);
        const Seat& s = scene.seats[people.seat(i, t)];
        EXPECT_LT((p.joints[kMidHip].pos.head<2>() - s.position).norm(), 0.1);
      }
      prev = p;
    }
  }
  EXPECT_GT(std::count_if(sat.begin(), sat.end(), [](int n) { return n > 0; }), 0) << "nobody sat down";
}

// Smallest floor distance between two persons' mid-hips over the run, and the time spent closer than 0.4 m.
std::pair<double, double> closest_approach(const People& people, double duration) {
  double min_d = 1e9, close_s = 0;
  for (double t = 0; t < duration; t += 1 / 30.0) {
    double frame_min = 1e9;
    for (int i = 0; i < people.size(); ++i)
      for (int j = i + 1; j < people.size(); ++j)
        frame_min = std::min(
            frame_min,
            (people.pose(i, t).joints[kMidHip].pos.head<2>() - people.pose(j, t).joints[kMidHip].pos.head<2>()).norm());
    min_d = std::min(min_d, frame_min);
    if (frame_min < 0.4) close_s += 1 / 30.0;
  }
  return {min_d, close_s};
}

TEST(People, KeepApartWhereTheScriptsAloneWalkThroughEachOther) {
  const HallScene scene = default_hall();
  PeopleOptions o;
  o.duration_s = 35;
  PeopleOptions no_spacing = o;
  no_spacing.min_separation_m = 0;  // the scripts alone
  const auto [raw_min, raw_close] = closest_approach(People(scene, no_spacing), o.duration_s);
  const auto [min_d, close] = closest_approach(People(scene, o), o.duration_s);
  std::printf("closest mid-hips: scripts alone %.3f m (%.1f s closer than 0.4 m), with spacing %.3f m (%.1f s)\n",
              raw_min, raw_close, min_d, close);
  EXPECT_LT(raw_min, 0.3) << "the default scripts should contain a pass-through, else this test shows nothing";
  EXPECT_GT(min_d, 0.5);  // target 0.6; the relaxation is approximate near seated persons
  EXPECT_EQ(close, 0.0);
}

TEST(People, NoTwoPeopleShareAChairAndTheMovedChairIsNotUsed) {
  const HallScene scene = default_hall();
  PeopleOptions o;
  o.duration_s = 60;
  o.sit_probability = 0.6;
  const People people(scene, o);
  for (double t = 0; t < 60; t += 0.5) {
    std::vector<int> used;
    for (int i = 0; i < people.size(); ++i)
      if (const int s = people.seat(i, t); s >= 0) {
        EXPECT_EQ(std::count(used.begin(), used.end(), s), 0) << "seat " << s << " t " << t;
        EXPECT_NE(scene.seats[s].chair, scene.moves[0].object);
        used.push_back(s);
      }
  }
}

}  // namespace
}  // namespace edgescene::sim
