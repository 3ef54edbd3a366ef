#include "sensor/detection.hpp"

#include <gtest/gtest.h>

namespace edgescene::sensor {

TEST(Detection, IouOfKnownBoxes) {
  const Eigen::Vector4d a(0, 0, 10, 10), b(5, 0, 15, 10);
  EXPECT_NEAR(iou(a, b), 50.0 / 150.0, 1e-12);
  EXPECT_NEAR(iou(a, a), 1.0, 1e-12);
  EXPECT_EQ(iou(a, Eigen::Vector4d(20, 20, 30, 30)), 0.0);
  EXPECT_EQ(iou(a, Eigen::Vector4d(3, 3, 3, 3)), 0.0);  // empty box
}

}  // namespace edgescene::sensor
