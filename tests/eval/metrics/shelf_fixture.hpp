#pragma once
// A Shelf-14 pose for the metric tests.
#include "eval/metrics/shelf_joints.hpp"

namespace edgescene::test {

/// A standing person facing +y, Shelf-14 order, metres (limbs ~0.25–0.45 m; shoulders 0.40 m apart,
/// hips 0.20 m), shifted by (x0, y0).
inline eval::Shelf14 standing(double x0 = 0, double y0 = 0) {
  eval::Shelf14 s;
  s.col(0) << -0.10, 0, 0.05;  // R-ankle
  s.col(1) << -0.10, 0, 0.50;  // R-knee
  s.col(2) << -0.10, 0, 0.95;  // R-hip
  s.col(3) << 0.10, 0, 0.95;   // L-hip
  s.col(4) << 0.10, 0, 0.50;   // L-knee
  s.col(5) << 0.10, 0, 0.05;   // L-ankle
  s.col(6) << -0.22, 0, 0.85;  // R-wrist
  s.col(7) << -0.22, 0, 1.12;  // R-elbow
  s.col(8) << -0.20, 0, 1.42;  // R-shoulder
  s.col(9) << 0.20, 0, 1.42;   // L-shoulder
  s.col(10) << 0.22, 0, 1.12;  // L-elbow
  s.col(11) << 0.22, 0, 0.85;  // L-wrist
  s.col(12) << 0, 0, 1.50;     // bottom-head
  s.col(13) << 0, 0.05, 1.75;  // top-head
  s.row(0).array() += x0;
  s.row(1).array() += y0;
  return s;
}

}  // namespace edgescene::test
