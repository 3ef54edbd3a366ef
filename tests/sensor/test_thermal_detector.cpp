#include "sensor/thermal_detector.hpp"

#include <gtest/gtest.h>

#include "core/semantic_classes.hpp"

namespace edgescene::sensor {
namespace {

// A 160×120 Lepton-like image at 20 °C (85) with warm rectangles (34 °C ≈ 145) for people.
ImageU8 thermal_with(const std::vector<Eigen::Vector4i>& people) {
  ImageU8 img(160, 120, 1, 85);
  for (const auto& b : people)
    for (int y = b[1]; y < b[3]; ++y)
      for (int x = b[0]; x < b[2]; ++x) img.at(x, y) = 145;
  img.at(5, 5) = 200;  // a hot pixel: noise, below the size filter
  return img;
}

TEST(ThermalDetector, FindsKnownPeopleWithExactBoxes) {
  ThermalDetector det;
  const auto d = det.detect(thermal_with({{20, 30, 35, 90}, {100, 40, 112, 100}}));
  ASSERT_EQ(d.size(), 2u);
  std::vector<Eigen::Vector4d> boxes{d[0].box, d[1].box};
  std::sort(boxes.begin(), boxes.end(), [](auto& a, auto& b) { return a[0] < b[0]; });
  EXPECT_EQ(boxes[0], Eigen::Vector4d(20, 30, 35, 90));
  EXPECT_EQ(boxes[1], Eigen::Vector4d(100, 40, 112, 100));
  for (const auto& x : d) {
    EXPECT_EQ(x.cls, semantic::kPerson);
    EXPECT_EQ(x.source, DetectionSource::kThermal);
    EXPECT_NEAR(x.score, 1.0, 1e-9);
  }
}

TEST(ThermalDetector, RejectsWarmBackgroundAndLyingBlobsAndBadImages) {
  ThermalDetector det;
  EXPECT_TRUE(det.detect(thermal_with({{0, 0, 160, 120}})).empty());   // whole image warm
  EXPECT_TRUE(det.detect(thermal_with({{10, 50, 100, 60}})).empty());  // 90×10: a radiator, not a person
  EXPECT_THROW(det.detect(ImageU8{}), std::invalid_argument);
  EXPECT_THROW(det.detect(ImageU8(10, 10, 3)), std::invalid_argument);
}

TEST(ThermalDetector, BoxProjectsIntoTheColourImageThroughDepth) {
  // Thermal camera 2 cm right of the colour camera, same orientation; a person plane at 3 m.
  ThermalCamera th;
  th.K << 100, 0, 79.5, 0, 100, 59.5, 0, 0, 1;
  th.T_colour_thermal.translation() = Eigen::Vector3d(0.02, 0, 0);
  Eigen::Matrix3d Kc;
  Kc << 400, 0, 319.5, 0, 400, 239.5, 0, 0, 1;
  const DepthImage depth(640, 480, 1, 3.f);
  Detection tb;
  tb.box = Eigen::Vector4d(60, 20, 90, 100);
  const auto p = project_thermal_box(tb, depth, Kc, th);
  ASSERT_TRUE(p);
  // Expected: corner (u, v) at 3 m in thermal → colour: x_c = (u − 79.5)/100·3 + 0.02.
  auto to_colour = [&](double u, double v) {
    const Eigen::Vector3d X((u - 79.5) / 100 * 3 + 0.02, (v - 59.5) / 100 * 3, 3);
    return Eigen::Vector2d(400 * X.x() / 3 + 319.5, 400 * X.y() / 3 + 239.5);
  };
  EXPECT_NEAR(p->box[0], to_colour(60, 20).x(), 1e-6);
  EXPECT_NEAR(p->box[1], to_colour(60, 20).y(), 1e-6);
  EXPECT_NEAR(p->box[2], to_colour(90, 100).x(), 1e-6);
  EXPECT_NEAR(p->box[3], to_colour(90, 100).y(), 1e-6);
  EXPECT_FALSE(project_thermal_box(tb, DepthImage(640, 480, 1, 0.f), Kc, th));  // no valid depth
}

}  // namespace
}  // namespace edgescene::sensor
