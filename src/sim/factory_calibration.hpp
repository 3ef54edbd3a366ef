#pragma once
// The spread between the factory calibrations of nominally identical cameras, for simulated rigs.
#include <Eigen/Core>
#include <random>

#include "core/camera.hpp"

namespace edgescene::sim {

struct FactoryCalibration {
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  Distortion distortion;
};

/// Nominal intrinsics jittered as factory calibrations differ: focal ±1 %, aspect ±0.2 %, principal point
/// ± `principal_px`, k1/k2 scaled by 1 ± `radial_spread`. Draws exactly five values from `rng`.
inline FactoryCalibration factory_calibration(double focal_px, const Eigen::Vector2i& image_size, double principal_px,
                                              const Distortion& nominal, double radial_spread, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  FactoryCalibration c;
  c.K(0, 0) = focal_px * (1 + 0.01 * unit(rng));
  c.K(1, 1) = c.K(0, 0) * (1 + 0.002 * unit(rng));
  c.K(0, 2) = (image_size.x() - 1) / 2.0 + principal_px * unit(rng);
  c.K(1, 2) = (image_size.y() - 1) / 2.0 + principal_px * unit(rng);
  c.distortion = nominal;
  const double f = 1 + radial_spread * unit(rng);
  c.distortion.k1 *= f;
  c.distortion.k2 *= f;
  return c;
}

}  // namespace edgescene::sim
