#pragma once
// Multi-person tracking with persistent ids (docs/reference/original-system.md §4.2): Hungarian assignment on a
// velocity-normalised joint distance, birth of unmatched persons, death after a timeout, merge of
// duplicate tracks. A track is published once confirmed: after a few observations, or at once when the
// first estimate is already well supported (many joints from ≥ 3 views) — so real persons appear from their first
// frame while two-view ghosts must persist to be shown. Each joint's velocity and uncertainty come from a
// Kalman filter (joint_motion.hpp; ours), which also gives the skeleton model its temporal prior.
#include <array>
#include <vector>

#include "backend/pose3d/body_model.hpp"
#include "backend/pose3d/joint_motion.hpp"
#include "backend/pose3d/skeleton_model.hpp"
#include "core/person.hpp"

namespace edgescene::pose3d {

struct TrackerOptions {
  double max_cost = 1.0;         ///< reject pairs above (original)
  double min_dt = 0.3;           ///< s: floor of the time scale in the cost (original)
  double timeout = 1.0;          ///< s: a track unseen this long dies (original)
  double merge_distance = 0.20;  ///< m: tracks closer on average are merged (original)
  /// Also merge a track not seen now whose prediction lies within merge_distance of one seen now
  /// (ours; the original merges only tracks seen in the same frame). tracker.cpp says why.
  bool merge_unseen = true;
  /// m on the floor plane (ours; 0 = off): two people's pelvises are never this close. A detection the
  /// cost leaves unassigned whose mid-hip lies this near a track's prediction belongs to that track
  /// when no other detection claims it, and is a duplicate (kDuplicate) of the detection that does.
  double min_separation = 0.3;
  int confirm_observations = 3;     ///< observations before a track is published (original: > 10 at 30 Hz)
  int instant_confirm_joints = 15;  ///< … or at once with this many joints triangulated
  int instant_confirm_views = 3;    ///< … from at least this many cameras (two false detections in two
                                    ///< views can look like one person; a third view rarely agrees)
  int velocity_window = 3;          ///< frames averaged for the velocity (original; without motion_filter)
  double min_conf = 0.10;           ///< joints below are ignored in the cost (original)
  /// m/s per joint (original: torso 1, elbows/knees/head 2, wrists/ankles 3).
  std::array<double, kNumJoints> velocity_sigma = {2, 2, 2, 2, 2, 1, 1, 2, 2, 3, 3, 1, 1, 2, 2, 3, 3, 1, 1};
  /// A Kalman filter per joint (joint_motion.hpp; ours): the velocity, and the covariance of the skeleton
  /// model's temporal prior, from a constant-velocity model with white-noise acceleration. false = the
  /// original's mean of the last velocity_window differences and the skeleton model's fixed temporal σ.
  /// update() takes each refined joint as the position's posterior, which it is when the skeleton
  /// model's temporal factor is on (the default); without it the filter is somewhat over-confident.
  bool motion_filter = true;
  /// m/s^1.5 per joint, 2 s^-½ × velocity_sigma: within a second the torso's velocity can change by
  /// ≈ 2 m/s (starting or stopping a walk), an ankle's or a wrist's by ≈ 6 m/s (a swing peaks near
  /// 4 m/s within 0.4 s). Chosen from these magnitudes, not fitted (docs/pose.md "Motion filter").
  std::array<double, kNumJoints> acceleration_noise = {4, 4, 4, 4, 4, 2, 2, 4, 4, 6, 6, 2, 2, 4, 4, 6, 6, 2, 2};
  double initial_velocity_sigma = 1.5;  ///< m/s: a new joint's velocity is unknown up to a brisk walk
  BodyModelOptions body;                ///< each track's own bone lengths (body_model.hpp)
};

struct Track {
  int id = -1;
  Person3D person;  ///< latest (refined) estimate
  Stamp stamp = 0;  ///< time of the latest estimate
  int observations = 0;
  bool confirmed = false;
  std::array<Stamp, kNumJoints> joint_stamp{};  ///< when each joint was last measured
  std::array<Eigen::Vector3d, kNumJoints>
      velocity{};  ///< the motion filter's (or the mean of the last velocity_window differences)
  std::array<std::array<Eigen::Vector3d, 4>, kNumJoints> vel_history{};
  std::array<int, kNumJoints> vel_count{};
  std::array<Matrix6d, kNumJoints> motion{};  ///< (position, velocity) covariance at `stamp` (motion_filter)
  BodyModel body;                             ///< the person's own bone lengths
  BoneLengths bones{};  ///< body.lengths(), refreshed on each update (the skeleton prior points at it)

  /// Constant-velocity extrapolation to `t` (covariances grown by `q` m/s · Δt).
  Person3D predict(Stamp t, double q) const;
};

class Tracker {
 public:
  explicit Tracker(TrackerOptions options = {}) : o_(options) {}

  static constexpr int kDuplicate = -2;
  /// For each detection the index of its track in tracks(), -1 (new), or kDuplicate: within
  /// min_separation of a detection a track claims (the caller drops it; update() ignores it).
  std::vector<int> assign(const std::vector<Person3D>& detections, Stamp stamp) const;
  /// Warm start and temporal prior of the skeleton model for a matched track.
  SkeletonPrior prior(int track_index, Stamp stamp) const;
  /// Applies the (refined) detections: updates matched tracks, births, deaths, merges. Returns the
  /// published persons (confirmed tracks seen at `stamp`) with their ids. `measured`, when given,
  /// holds the same detections before the skeleton model: the body models learn from them (from
  /// the refined ones otherwise, which are pulled towards the model's own lengths).
  std::vector<Person3D> update(const std::vector<Person3D>& detections, const std::vector<int>& assignment, Stamp stamp,
                               const std::vector<Person3D>* measured = nullptr);

  const std::vector<Track>& tracks() const { return tracks_; }
  long births() const { return next_id_; }

 private:
  /// motion_filter: propagates every joint's state to `stamp` and conditions the measured ones on `det`.
  void update_motion(Track& track, const Person3D& det, Stamp stamp) const;
  /// Without it: the original's velocity, the mean of the last velocity_window differences.
  void update_differences(Track& track, const Person3D& det, Stamp stamp) const;

  TrackerOptions o_;
  std::vector<Track> tracks_;
  int next_id_ = 0;
};

}  // namespace edgescene::pose3d
