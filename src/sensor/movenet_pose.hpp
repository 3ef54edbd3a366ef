#pragma once
// MoveNet SinglePose (Lightning 192 × 192 or Thunder 256 × 256, sensor/pose_model.hpp) as the top-down pose network:
// each person box enlarged 1.25 and fixed to the square input, one affine warp per crop, ALL crops in one batched run,
// the raw heads handed over as JointHeatmaps (heat, offsets, coarse joint locations from the centre + regression heads,
// grid_to_image). Decoding is decode_heatmaps().
#include <memory>
#include <string>

#include "sensor/inference_engine.hpp"
#include "sensor/pose_estimator.hpp"

namespace edgescene::sensor {

struct MoveNetOptions {
  std::string model = "third_party/models/movenet-lightning.onnx";  ///< scripts/fetch_models
  EngineOptions engine{};
  int input_size = 192;  ///< Lightning's square input (Thunder: 256); the output grid is input / 4
  double crop_factor =
      1.25;  ///< docs/reference/original-system.md §3.3: box enlarged by 1.25 (prev_crop_factor, calc_crop_info)
  int max_batch = 16;  ///< crops per network run (the original's largest engine: 15)
  /// How one call's crops use the engine's `threads` cores. true (default, ONNX Runtime only): `threads`
  /// sessions of one thread each, the crops split between them and run side by side (one crop: one
  /// session). false: one session whose layers use all `threads` (intra-op parallelism). MoveNet's
  /// layers are too small to split well: 6 crops 17.1–17.5 ms split against 22.5–22.8 ms intra-op on
  /// this 2-core VM, and one crop 5.8–6.0 on one thread against 6.4–6.6 on two (docs/sensor-inference.md).
  /// OpenCV DNN sets its thread count process-wide, so it always runs intra-op.
  bool split_batch = true;
  double centre_distance_bias = 1.8;  ///< MoveNet's own centre weighting 1 / (d + 1.8) (docs/reference/peers.md §2)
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
  std::vector<JointHeatmaps> run_on(InferenceEngine& engine, const ImageU8& rgb,
                                    const std::vector<Eigen::Vector4d>& boxes);
  MoveNetOptions options_;
  std::vector<std::unique_ptr<InferenceEngine>> engines_;  ///< one, or one per core (split_batch)
  int heat_ = 0, centre_ = 1, regress_ = 2, offsets_ = 3;
};

}  // namespace edgescene::sensor
