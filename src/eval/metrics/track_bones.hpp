#pragma once
// Bone lengths and stature of each published track, measured on the fused output: the mean length
// of every skeleton bone over the frames where both its joints are valid.
#include <map>
#include <vector>

#include "core/person.hpp"

namespace edgescene::eval {

struct TrackBones {
  int frames = 0;
  std::vector<double> mean_m;  ///< per bone of bone_priors(), NaN when never seen
  double stature_m = 0;        ///< estimated_stature() of the means (NaN when a bone it needs is missing)
};

/// Per track id, over all frames.
std::map<int, TrackBones> track_bone_lengths(const std::vector<std::vector<Person3D>>& frames);

}  // namespace edgescene::eval
