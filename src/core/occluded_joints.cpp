#include "core/occluded_joints.hpp"

namespace edgescene {

std::array<bool, kNumJoints> occluded_joints(int track_id, const std::vector<Feedback>& feedback) {
  std::array<int, kNumJoints> seen{}, hidden{};
  for (const Feedback& f : feedback)
    for (const FeedbackPerson& fp : f.persons)
      if (fp.track_id == track_id)
        for (int j = 0; j < kNumJoints; ++j)
          if (fp.joints[j].valid()) ++seen[j], hidden[j] += fp.joints[j].occluded ? 1 : 0;
  std::array<bool, kNumJoints> occ{};
  for (int j = 0; j < kNumJoints; ++j) occ[j] = seen[j] > 0 && 2 * hidden[j] >= seen[j];
  return occ;
}

}  // namespace edgescene
