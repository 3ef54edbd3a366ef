#pragma once
// MoveNet SinglePose (Lightning 192 × 192, from @vladmandic/human) as the top-down pose network: each
// person box enlarged 1.25 and fixed to the square input, one affine warp per crop, ALL crops in one
// batched run, the raw heads handed over as JointHeatmaps (heat, offsets, coarse joint locations from
// the centre + regression heads, grid_to_image). Decoding is decode_heatmaps().
#include <memory>
#include <string>

#include "sensor/inference_engine.hpp"
#include "sensor/pose_estimator.hpp"

namespace edgescene::sensor {

struct MoveNetOptions {
  std::string model = "third_party/models/movenet-lightning.onnx";  ///< scripts/fetch_models
  EngineOptions engine{};
  int input_size = 192;        ///< Lightning's square input (Thunder: 256)
  double crop_factor = 1.25;   ///< original.md §3.3: box enlarged by 1.25 (prev_crop_factor, calc_crop_info)
  int max_batch = 16;          ///< crops per network run (the original's largest engine: 15)
  double centre_distance_bias = 1.8;  ///< MoveNet's own centre weighting 1 / (d + 1.8) (ecosystem.md §2)
};

/// The square crop MoveNetPose cuts for `box` (x0 y0 x1 y1 px): same centre, side = factor · max side.
Eigen::Vector4d square_crop(const Eigen::Vector4d& box, double factor);

class MoveNetPose final : public PoseEstimator {
 public:
  /// Opens the model; throws std::runtime_error (naming the file) when it is missing or invalid.
  explicit MoveNetPose(MoveNetOptions options = {});
  ~MoveNetPose() override;
  std::vector<JointHeatmaps> estimate(const ImageU8& rgb, const std::vector<Eigen::Vector4d>& boxes) override;
  /// The same, one network run per crop (for `bench cnn`: batched vs one by one).
  std::vector<JointHeatmaps> estimate_one_by_one(const ImageU8& rgb, const std::vector<Eigen::Vector4d>& boxes);
  const MoveNetOptions& options() const { return options_; }

 private:
  std::vector<JointHeatmaps> run_batch(const ImageU8& rgb, const std::vector<Eigen::Vector4d>& boxes);
  MoveNetOptions options_;
  std::unique_ptr<InferenceEngine> engine_;
  int heat_ = 0, centre_ = 1, regress_ = 2, offsets_ = 3;
};

}  // namespace edgescene::sensor
