#pragma once
// The animated persons of a simulated hall: each follows a seeded script of activities (walking along
// the lanes between furniture, standing, turning in place, walking to a free chair and sitting down,
// getting up again). Poses are COCO-17 (+ neck, mid-hip) skeletons with the bone priors' proportions
// times a body scale: procedural gait (sim/walker.hpp) while walking, a standing and a sitting pose
// otherwise, blended over short transitions so that no joint jumps.
//
// People keep apart: the scripts are planned independently, then a spacing pass (sampled at
// `spacing_rate_hz`) sidesteps everyone who is not seated so that no two mid-hips come closer than
// `min_separation_m` on the ground plane (a real person cannot stand inside another). They still pass
// through chair backrests on the last step to a seat. Deterministic in (scene, options).
#include <cstdint>
#include <vector>

#include "core/person.hpp"
#include "sim/hall_scene.hpp"
#include "sim/motion_clip.hpp"

namespace edgescene::sim {

struct PeopleOptions {
  int persons = 8;  ///< paper §4: 8 persons
  std::uint64_t seed = 1;
  double duration_s = 120;                      ///< scripts cover this long; afterwards everyone stands still
  double speed_min = 1.0, speed_max = 1.4;      ///< m/s; normal adult walking speeds
  double scale_min = 0.92, scale_max = 1.08;    ///< body size vs. the bone priors (≈ 1.6–1.9 m tall)
  double lane_offset_max = 0.35;                ///< m; each person walks this far at most beside the lane's centre line
  double stand_min_s = 0.5, stand_max_s = 3.0;  ///< pauses at a destination (looking around)
  double sit_probability = 0.3;                 ///< a destination is a free chair with this probability
  double sit_min_s = 3, sit_max_s = 8;          ///< time seated
  double sit_transition_s = 1.2;                ///< sitting down / getting up (typical sit-to-stand duration 1–2 s)
  double turn_rate = 2.5;                       ///< rad/s turning in place (≈ 140°/s)
  double blend_s = 0.3;                         ///< pose blend between activities
  double min_separation_m =
      0.6;  ///< mid-hip to mid-hip on the floor; two torsos (capsule radius ≈ 0.17 m) plus swinging arms
  double max_sidestep_m = 0.6;  ///< the spacing pass moves a person at most this far off its script
  double sidestep_return =
      0.05;  ///< share of the sidestep given back per sample when free (≈ 0.7 s to return at 30 Hz)
  double spacing_rate_hz = 30;  ///< the spacing pass's sample rate (the sim's frame rate)
};

enum class Activity { kWalk, kTurn, kStand, kSitDown, kSit, kStandUp };

class People {
 public:
  People(const HallScene& scene, const PeopleOptions& options);

  int size() const { return static_cast<int>(persons_.size()); }
  /// True pose of person i at time t ≥ 0 (s since the start), world frame, id = i, all joints valid.
  Person3D pose(int i, double t) const;
  Activity activity(int i, double t) const;
  double scale(int i) const { return persons_[i].scale; }
  /// Seat index (into scene.seats) person i uses at time t, −1 when not on a chair.
  int seat(int i, double t) const;

 private:
  struct Segment {
    Activity kind = Activity::kStand;
    double t0 = 0, t1 = 0;
    Eigen::Vector2d p0 = Eigen::Vector2d::Zero(), p1 = Eigen::Vector2d::Zero();
    double yaw0 = 0, yaw1 = 0;
    double clip_t0 = 0;  ///< walker clip time at t0 (gait continues across walks)
    int seat = -1;
  };
  struct Script {
    double scale = 1;
    MotionClip walk;
    Person3D stand_local, sit_local;
    std::vector<Segment> segments;
  };
  Person3D segment_pose(const Script& s, const Segment& g, double t) const;
  Person3D blended_pose(const Script& s, int k, double t) const;
  const Segment& segment_at(const Script& s, double t, int* index) const;
  Person3D script_pose(int i, double t) const;  ///< the script alone, before spacing
  void plan_spacing();
  Eigen::Vector2d sidestep(int i, double t) const;

  PeopleOptions options_;
  std::vector<Script> persons_;
  std::vector<std::vector<Eigen::Vector2d>> sidestep_;  ///< per person, per spacing sample
};

}  // namespace edgescene::sim
