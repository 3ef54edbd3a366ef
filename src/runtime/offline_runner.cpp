#include "runtime/offline_runner.hpp"

#include "core/order_statistics.hpp"

#include <algorithm>
#include <chrono>
#include <numeric>

namespace edgescene::runtime {

pose3d::PoseFrameResult OfflineRunner::process(const std::vector<PoseView>& views) {
  pose3d::FrameSet set;
  set.views = views;
  for (const auto& v : set.views) set.stamp = std::max(set.stamp, v.stamp);
  const auto t0 = std::chrono::steady_clock::now();
  pose3d::PoseFrameResult r = pipeline_.process(set);
  ms_.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  return r;
}

double OfflineRunner::mean_ms() const {
  return ms_.empty() ? 0 : std::accumulate(ms_.begin(), ms_.end(), 0.0) / static_cast<double>(ms_.size());
}

double OfflineRunner::median_ms() const { return median(ms_); }

}  // namespace edgescene::runtime
