#pragma once
// Rendering what one simulated camera sees, by ray casting (sim/scene_raycaster.hpp): metric depth
// along the optical axis with the D455's range-dependent noise, per-pixel ground-truth classes, and
// thermal intensity. The static hall is rendered once per geometry change; the people are overlaid
// per frame inside their projected bounds only, which is what makes 30 Hz depth affordable.
#include <cstdint>
#include <random>

#include "core/camera.hpp"
#include "core/image.hpp"
#include "sim/scene_raycaster.hpp"

namespace edgescene::sim {

struct DepthNoiseOptions {
  // RealSense depth RMS error model (Intel, "Tuning depth cameras for best performance"):
  // σ_z = z² · subpixel / (f_px · baseline).
  double subpixel = 0.08;   ///< px; typical D4xx sub-pixel disparity RMS
  double baseline = 0.095;  ///< m; D455 stereo baseline
  double focal_px = 424;    ///< px; D455 depth at 848×480
  double min_depth = 0.4;   ///< m; D455 minimum range at 848×480 (datasheet ≈ 0.4 m)
  double max_depth = 12.0;  ///< m; beyond, no depth (docs/reference/original-system.md §3.9 keeps ≤ 12 m)
  double sigma(double z) const { return z * z * subpixel / (focal_px * baseline); }
};

struct ThermalOptions {
  double body_celsius = 31;     ///< clothed body surface (skin ≈ 34 °C, clothes a few degrees less)
  double ambient_celsius = 21;  ///< indoor surfaces
  double screen_celsius = 30;   ///< powered screens are warm
  double range_celsius = 60;  ///< docs/reference/original-system.md §3.8: Lepton 16-bit mapped linearly over 0–60 °C
};

/// Unit ray directions (world frame) of every pixel centre, and depth per unit of ray length.
struct RayTable {
  int width = 0, height = 0;
  std::vector<Eigen::Vector3f> dir;
  std::vector<float> z_per_t;
};
RayTable make_ray_table(const Camera& camera);

/// Labels per pixel: semantic class (core/semantic_classes.hpp), −1 = nothing.
using LabelImage = Image<std::int8_t>;

/// Static hall only (no bodies): noiseless depth (0 beyond the hall, never the case inside) and labels.
void render_static(const SceneRaycaster& scene, const Camera& camera, const RayTable& rays, DepthImage& depth,
                   LabelImage& labels);

/// Overlays every body closer than what the images hold: depth (noiseless) and label kPerson.
/// `person_index`, if given, receives the body index per pixel (−1 elsewhere).
void overlay_bodies(const SceneRaycaster& scene, const Camera& camera, const RayTable& rays, DepthImage& depth,
                    LabelImage& labels, Image<std::int8_t>* person_index = nullptr);

/// Pixel rectangle (x0, y0, x1, y1 inclusive) that contains the projection of a sphere; the whole
/// image when the sphere reaches behind the camera; empty (x0 > x1) when it projects outside.
Eigen::Vector4i sphere_bounds(const Camera& camera, const Eigen::Vector3d& center, double radius);

/// Sensor depth from noiseless depth: N(0, σ(z)²) per pixel from a fixed unit-normal pattern (so that
/// a frame costs one multiply-add per pixel), then the sensor's range limits.
void apply_depth_noise(const DepthImage& clean, const std::vector<float>& unit_noise, const DepthNoiseOptions& options,
                       DepthImage& out);
std::vector<float> unit_normal_pattern(std::size_t n, std::mt19937_64& rng);

/// 8-bit thermal image of a thermal camera (its own intrinsics and pose) by ray casting.
ImageU8 render_thermal(const SceneRaycaster& scene, const Camera& thermal_camera, const ThermalOptions& options = {});
/// The same from a label image already rendered for the thermal camera (people = body temperature).
ImageU8 thermal_image(const LabelImage& labels, const ThermalOptions& options = {});

}  // namespace edgescene::sim
