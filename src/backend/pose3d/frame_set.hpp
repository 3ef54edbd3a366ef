#pragma once
// A synchronised set of per-camera 2D pose lists: one entry per rig camera, in rig order.
#include <vector>

#include "core/person.hpp"

namespace edgescene::pose3d {

struct FrameSet {
  Stamp stamp = 0;              ///< pivot stamp (the newest view)
  std::vector<PoseView> views;  ///< rig order; a camera without data has an empty person list
};

}  // namespace edgescene::pose3d
