#pragma once
// Runs the pose backend over already synchronised frames (data sets) and times each step.
#include <vector>

#include "backend/pose3d/pose_pipeline.hpp"

namespace edgescene::runtime {

class OfflineRunner {
 public:
  explicit OfflineRunner(pose3d::PosePipeline& pipeline) : pipeline_(pipeline) {}

  /// One frame: the views of one instant (stamp = the newest view's), processed and timed.
  pose3d::PoseFrameResult process(const std::vector<PoseView>& views);

  double mean_ms() const;
  double median_ms() const;

 private:
  pose3d::PosePipeline& pipeline_;
  std::vector<double> ms_;
};

}  // namespace edgescene::runtime
