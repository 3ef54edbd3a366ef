#include "eval/metrics/map_accuracy.hpp"

#include <algorithm>

namespace edgescene::eval {

MapAccuracy map_class_accuracy(const std::vector<LabelledVoxel>& voxels, const SurfaceClasses& truth) {
  MapAccuracy a;
  for (const LabelledVoxel& v : voxels) {
    const std::vector<int> classes = truth(v.position);
    const bool ok = std::find(classes.begin(), classes.end(), v.cls) != classes.end();
    ++a.voxels;
    a.correct += ok;
    a.phantom += classes.empty();
    if (!v.prior) {
      ++a.observed;
      a.observed_correct += ok;
    }
  }
  return a;
}

}  // namespace edgescene::eval
