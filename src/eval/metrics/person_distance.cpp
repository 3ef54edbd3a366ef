#include "eval/metrics/person_distance.hpp"

#include <limits>

namespace edgescene::eval {

double coco_mean_distance(const Person3D& a, const Person3D& b) {
  double sum = 0;
  int n = 0;
  for (int j = 0; j < kNumCocoJoints; ++j)
    if (a.joints[j].valid() && b.joints[j].valid()) {
      sum += (a.joints[j].pos - b.joints[j].pos).norm();
      ++n;
    }
  return n ? sum / n : std::numeric_limits<double>::infinity();
}

}  // namespace edgescene::eval
