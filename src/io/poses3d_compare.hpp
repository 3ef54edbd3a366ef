#pragma once
// Two runs' fused 3D persons compared (e.g. `backend --poses-out` of the distributed sensors against
// `mocap --out`'s poses3d.jsonl on the same recordings): frames paired by stamp, persons paired per
// frame by the Hungarian method on their mean joint distance, then the distances of the joints both
// have; and each run's number of long tracks.
#include <filesystem>
#include <vector>

#include "io/poses3d_jsonl.hpp"

namespace edgescene::io {

struct Poses3dCompareOptions {
  /// b's stamps are mapped onto a's as (stamp_b − b_offset_ns) · b_scale + a_offset_ns before pairing:
  /// a distributed run stamps start + t / speed, mocap stamps video time t, so b_offset = start and
  /// b_scale = speed pair them.
  Stamp a_offset_ns = 0, b_offset_ns = 0;
  double b_scale = 1;
  Stamp tolerance_ns = 8'000'000;      ///< half a frame at 60 fps: the nearest frame only
  double max_person_distance_m = 0.5;  ///< farther apart: not the same person (a miss on both sides)
  double long_track_fraction = 0.8;    ///< a long track: present in at least this share of its run's frames
};

struct Poses3dComparison {
  long frames_a = 0, frames_b = 0, matched_frames = 0;
  long person_pairs = 0, joint_pairs = 0;
  double median_joint_distance_m = 0;  ///< over all joint pairs; 0 when there are none
  int long_tracks_a = 0, long_tracks_b = 0;
};

/// Ids of the tracks present in at least `fraction` of the frames.
std::vector<int> long_tracks(const std::vector<Poses3dFrame>& frames, double fraction);

Poses3dComparison compare_poses3d(const std::vector<Poses3dFrame>& a, const std::vector<Poses3dFrame>& b,
                                  const Poses3dCompareOptions& options = {});
Poses3dComparison compare_poses3d(const std::filesystem::path& a, const std::filesystem::path& b,
                                  const Poses3dCompareOptions& options = {});

}  // namespace edgescene::io
