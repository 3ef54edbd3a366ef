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
        if (b.a != kREye && b.a != kLEye && b.b != kREye && b.b != kLEye)
          EXPECT_NEAR((p.joints[b.a].pos - p.joints[b.b].pos).norm(), b.length * people.scale(i), 0.1 * b.length + 0.03)
              << joint_name(b.a) << "-" << joint_name(b.b) << " person " << i << " t " << t;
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
