#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/look_at.hpp"
#include "core/semantic_classes.hpp"
#include "sim/camera_render.hpp"

namespace edgescene::sim {
namespace {

Camera down_camera(const Eigen::Vector3d& at) {
  Eigen::Matrix3d K;
  K << 200, 0, 99.5, 0, 200, 74.5, 0, 0, 1;
  return Camera("down", CameraKind::kRgbd, {200, 150}, K, Distortion{-0.03, 0.01, 0, 0, 0},
                look_at(at, at - Eigen::Vector3d(0, 0, 1)));
}

TEST(CameraRender, KnownBoxAtKnownDepth) {
  // A 1 m high table box under a camera 3 m above the floor, looking straight down.
  const Box table{{4.5, 4.5, 0}, {5.5, 5.5, 1}, semantic::kTable};
  const SceneRaycaster scene({10, 10, 4}, {table});
  const Camera cam = down_camera({5, 5, 3});
  DepthImage depth;
  LabelImage labels;
  render_static(scene, cam, make_ray_table(cam), depth, labels);
  // Centre pixel: the box top, 2 m away along the optical axis.
  EXPECT_NEAR(depth.at(100, 75), 2.0, 1e-5);
  EXPECT_EQ(labels.at(100, 75), semantic::kTable);
  // A corner pixel: the floor, 3 m along the optical axis (a plane parallel to the image).
  EXPECT_NEAR(depth.at(2, 2), 3.0, 1e-5);
  EXPECT_EQ(labels.at(2, 2), semantic::kFloor);
  // Every pixel whose back-projection at its depth lies on the box top says table.
  int on_top = 0;
  for (int v = 0; v < 150; ++v)
    for (int u = 0; u < 200; ++u) {
      const Eigen::Vector3d X = cam.back_project({u, v}, depth.at(u, v));
      if (labels.at(u, v) == semantic::kTable) {
        ++on_top;
        EXPECT_NEAR(X.z(), 1.0, 1e-4);
        EXPECT_TRUE(X.x() >= 4.5 - 1e-4 && X.x() <= 5.5 + 1e-4 && X.y() >= 4.5 - 1e-4 && X.y() <= 5.5 + 1e-4);
      } else {
        EXPECT_NEAR(X.z(), 0.0, 1e-4);
      }
    }
  // The 1 m top at 2 m spans 100 px at the 200 px focal length (less a little lens barrel).
  EXPECT_NEAR(on_top, 100 * 100, 500);
}

// The projected hull of a sphere: inside the image, the whole image for one that fills the view
// even when its corners project beyond int's range through the distortion polynomial (about 1e10 px
// here; the cast was undefined), and empty for one beside the view.
TEST(CameraRender, SphereBoundsStayInsideTheImage) {
  const Camera cam = down_camera({5, 5, 10});
  const Eigen::Vector4i small = sphere_bounds(cam, {5, 5, 7}, 0.1);  // 3 m below: about 13 px across
  EXPECT_GE(small[0], 80);
  EXPECT_LE(small[2], 120);
  EXPECT_LE(small[0], small[2]);
  const Eigen::Vector2d far_corner = *cam.project({10, 10, 10 - 0.06});
  ASSERT_GT(far_corner.norm(), 3e9) << "the case needs corners beyond int's range";
  EXPECT_EQ(sphere_bounds(cam, {5, 5, 10 - 5.06}, 5.0), Eigen::Vector4i(0, 0, 199, 149));
  const Eigen::Vector4i beside = sphere_bounds(cam, {5 + 8, 5, 7}, 0.1);  // 69° off the axis
  EXPECT_GT(beside[0], beside[2]);
}

TEST(CameraRender, BodiesOverlayNearerThanTheScene) {
  const SceneRaycaster scene0({10, 10, 4}, {});
  const Camera cam = down_camera({5, 5, 3});
  const RayTable rays = make_ray_table(cam);
  DepthImage depth;
  LabelImage labels;
  render_static(scene0, cam, rays, depth, labels);
  SceneRaycaster scene = scene0;
  BodyVolume b;
  b.parts.push_back({{5, 5, 0.5}, {5, 5, 1.5}, 0.2});  // an upright capsule under the camera
  b.center = {5, 5, 1};
  b.radius = 0.75;
  scene.set_bodies({b});
  overlay_bodies(scene, cam, rays, depth, labels);
  EXPECT_EQ(labels.at(100, 75), semantic::kPerson);
  EXPECT_NEAR(depth.at(100, 75), 3.0 - 1.7, 1e-4);  // the cap's top: 1.5 + 0.2
  EXPECT_EQ(labels.at(2, 2), semantic::kFloor);
}

TEST(CameraRender, D455NoiseHasTheRangeDependentSigma) {
  DepthNoiseOptions o;
  DepthImage clean(400, 400, 1, 4.0f);
  std::mt19937_64 rng(3);
  const auto noise = unit_normal_pattern(clean.data.size(), rng);
  DepthImage out;
  apply_depth_noise(clean, noise, o, out);
  double s = 0, s2 = 0;
  for (float z : out.data) s += z - 4.0, s2 += (z - 4.0) * (z - 4.0);
  const double n = out.data.size(), mean = s / n, sd = std::sqrt(s2 / n - mean * mean);
  EXPECT_NEAR(sd, o.sigma(4.0), 0.02 * o.sigma(4.0));  // 16·0.08/(424·0.095) ≈ 3.2 cm at 4 m
  EXPECT_NEAR(mean, 0, 0.001);
  // Out of range: no depth.
  DepthImage far(4, 4, 1, 20.f), near(4, 4, 1, 0.2f);
  apply_depth_noise(far, noise, o, out);
  EXPECT_EQ(out.data[0], 0.f);
  apply_depth_noise(near, noise, o, out);
  EXPECT_EQ(out.data[0], 0.f);
}

TEST(CameraRender, ThermalShowsPeopleWarm) {
  SceneRaycaster scene({10, 10, 4}, {});
  BodyVolume b;
  b.parts.push_back({{5, 5, 0.5}, {5, 5, 1.5}, 0.2});
  b.center = {5, 5, 1};
  b.radius = 0.75;
  scene.set_bodies({b});
  const Camera cam = down_camera({5, 5, 3});
  const ImageU8 t = render_thermal(scene, cam);
  EXPECT_EQ(t.at(100, 75), static_cast<std::uint8_t>(31.0 / 60 * 255));
  EXPECT_EQ(t.at(2, 2), static_cast<std::uint8_t>(21.0 / 60 * 255));
}

}  // namespace
}  // namespace edgescene::sim
