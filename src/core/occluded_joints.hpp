#pragma once
// Which of a track's joints display as occluded (viewer, MCAP): a joint is occluded when at least half
// of the views whose feedback projects it flag it occluded.
#include <array>
#include <vector>

#include "core/feedback.hpp"

namespace edgescene {

std::array<bool, kNumJoints> occluded_joints(int track_id, const std::vector<Feedback>& feedback);

}  // namespace edgescene
