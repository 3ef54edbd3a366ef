#include <gtest/gtest.h>

#include "eval/metrics/map_accuracy.hpp"

namespace edgescene::eval {
namespace {

TEST(MapAccuracy, CountsVoxelsWhoseClassIsNearAndPhantoms) {
  // Truth: floor (2) below z = 0.1, a table (7) in x ∈ [1, 2] at any height, both near its foot.
  const SurfaceClasses truth = [](const Eigen::Vector3d& p) {
    std::vector<int> c;
    if (p.z() < 0.1) c.push_back(2);
    if (p.x() >= 1 && p.x() <= 2 && p.z() < 0.8) c.push_back(7);
    return c;
  };
  const std::vector<LabelledVoxel> voxels = {
      {{0.5, 0, 0.05}, 2, true},   // floor, prior, right
      {{1.5, 0, 0.05}, 7, false},  // table foot on the floor: right as table
      {{1.5, 0, 0.05}, 2, false},  // … and as floor
      {{1.5, 0, 0.5}, 2, false},   // table labelled floor: wrong
      {{5, 5, 1.5}, 7, false},     // nothing there: phantom, wrong
  };
  const MapAccuracy a = map_class_accuracy(voxels, truth);
  EXPECT_EQ(a.voxels, 5);
  EXPECT_EQ(a.correct, 3);
  EXPECT_EQ(a.observed, 4);
  EXPECT_EQ(a.observed_correct, 2);
  EXPECT_EQ(a.phantom, 1);
  EXPECT_DOUBLE_EQ(a.accuracy(), 60.0);
  EXPECT_DOUBLE_EQ(a.observed_accuracy(), 50.0);
  EXPECT_DOUBLE_EQ(map_class_accuracy({}, truth).accuracy(), 0.0);
}

}  // namespace
}  // namespace edgescene::eval
