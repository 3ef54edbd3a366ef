#pragma once
// What `edgescene mocap` measures without ground truth: per-track frame counts and continuity, the
// coefficient of variation of the limb bone lengths along a track, and percentiles.
#include <map>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "core/person.hpp"
#include "core/skeleton.hpp"

namespace edgescene::runtime {

/// The 8 limb bones: upper arm, forearm, thigh, shank, left and right.
constexpr std::pair<int, int> kLimbBones[8] = {{kLShoulder, kLElbow}, {kLElbow, kLWrist}, {kRShoulder, kRElbow},
                                               {kRElbow, kRWrist},    {kLHip, kLKnee},    {kLKnee, kLAnkle},
                                               {kRHip, kRKnee},       {kRKnee, kRAnkle}};

/// One track's fused joints by frame index.
struct TrackHistory {
  int id = -1;
  std::map<long, std::array<std::optional<Eigen::Vector3d>, kNumJoints>> frames;
  long first() const { return frames.empty() ? -1 : frames.begin()->first; }
  long last() const { return frames.empty() ? -1 : frames.rbegin()->first; }
};

/// Mean over the limb bones with ≥ 2 samples of std/mean of the bone's length along the track; NaN
/// when no bone has two.
double bone_cv(const TrackHistory& track);
/// Largest frame-to-frame step of the mid-hip (m) over consecutive frames of the track (an id swap
/// between two people shows as a jump of their distance); 0 with fewer than two such frames.
double max_pelvis_step(const TrackHistory& track);
/// The q-quantile (0…1, nearest rank) of the values; NaN when empty.
double quantile(std::vector<double> values, double q);

}  // namespace edgescene::runtime
