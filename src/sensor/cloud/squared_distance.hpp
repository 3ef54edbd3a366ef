#pragma once
// Squared distance in the operation order of nanoflann's L2_Simple_Adaptor: the grid searches that
// replaced KD-tree queries (kNN, Euclidean clustering) must decide d² < r² exactly as nanoflann did.
#include <Eigen/Core>

namespace edgescene::sensor::cloud {

inline float squared_distance(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  float r = 0;
  const float d0 = a.x() - b.x(), d1 = a.y() - b.y(), d2 = a.z() - b.z();
  r += d0 * d0;
  r += d1 * d1;
  r += d2 * d2;
  return r;
}

}  // namespace edgescene::sensor::cloud
