#pragma once
// Persons in an 8-bit thermal image (paper §3.1: the optional FLIR Lepton): people are warm blobs.
// Threshold, connected components (OpenCV), size filter; boxes in thermal pixels, and their projection
// into the colour image through the colour-aligned depth (docs/reference/original-system.md §3.8: box-centre median
// depth).
#include <Eigen/Geometry>
#include <optional>

#include "core/image.hpp"
#include "sensor/detection.hpp"
#include "sensor/person_detector.hpp"

namespace edgescene::sensor {

struct ThermalDetectorOptions {
  int threshold = 128;  ///< 8-bit level; 0–60 °C mapped linearly (docs/reference/original-system.md §3.8) → 128 ≈ 30
                        ///< °C, skin/clothes
  int min_area = 20;               ///< px of a 160×120 Lepton image; smaller blobs are noise (chosen)
  double max_area_fraction = 0.5;  ///< blobs above half the image are a warm background, not a person (chosen)
  double min_aspect = 0.3;         ///< height / width below this is not an upright or sitting person (chosen)
};

/// Blob detector on 1-channel 8-bit thermal images. Boxes are in thermal pixels (x0 y0 x1 y1, the
/// pixel extent +1 on the far side); score = fraction of the blob's pixels ≥ the threshold in its box.
class ThermalDetector : public PersonDetector {
 public:
  explicit ThermalDetector(const ThermalDetectorOptions& options = {}) : options_(options) {}
  Detections detect(const ImageU8& thermal) override;

 private:
  ThermalDetectorOptions options_;
};

/// The thermal camera relative to the colour camera.
struct ThermalCamera {
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();  ///< thermal pinhole
  Eigen::Isometry3d T_colour_thermal =
      Eigen::Isometry3d::Identity();  ///< thermal → colour frame (original: t = (−0.01155, 0.02348, 0))
};

struct ThermalProjectionOptions {
  int window_radius = 5;     ///< 11×11 median window at the box centre (docs/reference/original-system.md §3.8)
  double min_depth = 0.3;    ///< m (docs/reference/original-system.md §3.1)
  double max_depth = 10.0;   ///< m (docs/reference/original-system.md §3.1)
  double initial_depth = 3;  ///< m; first guess to find the centre in the colour-aligned depth (chosen: mid-room)
};

/// Projects a thermal box into the colour image: the centre's depth is the median of the colour-aligned
/// depth around where the thermal centre ray lands (two fixed-point steps from initial_depth), the
/// corners are back-projected at that depth and projected with K_colour. nullopt without valid depth.
std::optional<Detection> project_thermal_box(const Detection& thermal_box, const DepthImage& colour_depth,
                                             const Eigen::Matrix3d& K_colour, const ThermalCamera& thermal,
                                             const ThermalProjectionOptions& options = {});

}  // namespace edgescene::sensor
