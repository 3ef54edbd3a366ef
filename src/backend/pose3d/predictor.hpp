#pragma once
// Motion prediction that compensates the pipeline delay (paper §3.5; docs/reference/original-system.md §4.2).
//
// Each sensor measures its own feedback round-trip delay from the echoed stamp and reports it with its
// next poses; the backend keeps a moving average per camera (the original shares one value for all
// cameras; the authors left that open) and predicts each camera's feedback by that camera's delay.
#include <deque>
#include <vector>

#include "backend/pose3d/tracker.hpp"

namespace edgescene::pose3d {

struct PredictorOptions {
  double default_delay = 0.10;  ///< s: until a sensor reports one (original)
  int delay_window = 3;         ///< frames in the moving average (original)
  double max_delay = 1.0;       ///< s: reported delays above are ignored (sensor's validity window)
  double velocity_noise = 1.2;  ///< m/s: covariance growth σ = q·Δt (0.12 m at the default delay, as the
                                ///< original's fixed +0.12 m σ)
};

class DelayEstimator {
 public:
  DelayEstimator(int cameras, PredictorOptions options = {});
  /// Takes the delays the views of one frame set report (≤ 0 = none).
  void update(const std::vector<double>& reported);
  double delay(int camera) const;
  double mean_delay() const;

 private:
  PredictorOptions o_;
  std::vector<std::deque<double>> window_;
};

/// Confirmed persons of `tracks` seen at `stamp`, advanced by `delay` seconds with constant velocity.
std::vector<Person3D> predict_persons(const std::vector<Person3D>& fused, const Tracker& tracker, Stamp stamp,
                                      double delay, const PredictorOptions& options = {});

}  // namespace edgescene::pose3d
