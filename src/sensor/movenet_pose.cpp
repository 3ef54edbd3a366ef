#include "sensor/movenet_pose.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <exception>
#include <iterator>
#include <stdexcept>
#include <thread>

#include "sensor/image_tensor.hpp"

namespace edgescene::sensor {

Eigen::Vector4d square_crop(const Eigen::Vector4d& box, double factor) {
  const double cx = 0.5 * (box[0] + box[2]), cy = 0.5 * (box[1] + box[3]);
  const double half = 0.5 * factor * std::max({box[2] - box[0], box[3] - box[1], 1.0});
  return {cx - half, cy - half, cx + half, cy + half};
}

MoveNetPose::MoveNetPose(MoveNetOptions options) : options_(std::move(options)) {
  EngineBackend backend = options_.engine.backend;
  if (backend == EngineBackend::kAuto)
    backend = onnxruntime_available() ? EngineBackend::kOnnxRuntime : EngineBackend::kOpenCv;
  const int threads = std::max(1, options_.engine.threads);
  if (options_.split_batch && backend == EngineBackend::kOnnxRuntime && threads > 1) {
    EngineOptions one = options_.engine;
    one.threads = 1;
    for (int t = 0; t < threads; ++t) engines_.push_back(make_inference_engine(options_.model, one));
  } else {
    engines_.push_back(make_inference_engine(options_.model, options_.engine));
  }
  const auto names = engines_.front()->output_names();
  heat_ = output_index(names, "heat", options_.model);
  centre_ = output_index(names, "centre", options_.model);
  regress_ = output_index(names, "regress", options_.model);
  offsets_ = output_index(names, "offsets", options_.model);
}

MoveNetPose::~MoveNetPose() = default;

std::vector<JointHeatmaps> MoveNetPose::estimate(const ImageU8& rgb, const std::vector<Eigen::Vector4d>& boxes) {
  if (rgb.empty() || !rgb.consistent() || rgb.channels != 3)
    throw std::invalid_argument("MoveNetPose: empty or malformed RGB image");
  std::vector<JointHeatmaps> out;
  const std::size_t step = std::size_t(std::max(1, options_.max_batch));
  for (std::size_t i = 0; i < boxes.size(); i += step) {
    const std::vector<Eigen::Vector4d> part(boxes.begin() + long(i),
                                            boxes.begin() + long(std::min(boxes.size(), i + step)));
    auto maps = run_batch(rgb, part);
    std::move(maps.begin(), maps.end(), std::back_inserter(out));
  }
  return out;
}

std::vector<JointHeatmaps> MoveNetPose::estimate_one_by_one(const ImageU8& rgb,
                                                            const std::vector<Eigen::Vector4d>& boxes) {
  if (rgb.empty() || !rgb.consistent() || rgb.channels != 3)
    throw std::invalid_argument("MoveNetPose: empty or malformed RGB image");
  std::vector<JointHeatmaps> out;
  for (const auto& b : boxes) out.push_back(std::move(run_batch(rgb, {b}).front()));
  return out;
}

std::vector<JointHeatmaps> MoveNetPose::run_batch(const ImageU8& rgb, const std::vector<Eigen::Vector4d>& boxes) {
  const std::size_t groups = std::min(boxes.size(), engines_.size());
  if (groups <= 1) return run_on(*engines_.front(), rgb, boxes);
  // Contiguous groups of near-equal size, group g on session g: group 0 here, the others on their own
  // threads, started per call (bench cnn: 2 crops split take 6.0–6.3 ms against 5.7–5.9 ms for one, so
  // the start is small against a crop's ≈ 5 ms). Each crop's result is its session's.
  std::vector<std::vector<Eigen::Vector4d>> part(groups);
  for (std::size_t g = 0; g < groups; ++g)
    part[g].assign(boxes.begin() + long(boxes.size() * g / groups),
                   boxes.begin() + long(boxes.size() * (g + 1) / groups));
  std::vector<std::vector<JointHeatmaps>> maps(groups);
  std::vector<std::exception_ptr> errors(groups);
  std::vector<std::thread> pool;
  for (std::size_t g = 1; g < groups; ++g)
    pool.emplace_back([&, g] {
      try {
        maps[g] = run_on(*engines_[g], rgb, part[g]);
      } catch (...) {
        errors[g] = std::current_exception();
      }
    });
  try {
    maps[0] = run_on(*engines_[0], rgb, part[0]);
  } catch (...) {
    errors[0] = std::current_exception();
  }
  for (std::thread& t : pool) t.join();
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
  std::vector<JointHeatmaps> out;
  out.reserve(boxes.size());
  for (auto& m : maps) std::move(m.begin(), m.end(), std::back_inserter(out));
  return out;
}

std::vector<JointHeatmaps> MoveNetPose::run_on(InferenceEngine& engine, const ImageU8& rgb,
                                               const std::vector<Eigen::Vector4d>& boxes) {
  if (boxes.empty()) return {};
  const int S = options_.input_size;
  const cv::Mat src = as_mat(rgb);
  std::vector<cv::Mat> crops;
  std::vector<Eigen::Vector4d> squares;
  for (const auto& box : boxes) {
    const Eigen::Vector4d sq = square_crop(box, options_.crop_factor);
    const double s = S / (sq[2] - sq[0]);  // image px → crop px
    const cv::Matx23d M(s, 0, -s * sq[0], 0, s, -s * sq[1]);
    cv::Mat crop;
    cv::warpAffine(src, crop, M, cv::Size(S, S), cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar::all(0));
    crops.push_back(crop);
    squares.push_back(sq);
  }
  const std::vector<Tensor> out = engine.run(nhwc_tensor(crops));  // one batched run
  const Tensor& heat = out[std::size_t(heat_)];
  const Tensor& centre = out[std::size_t(centre_)];
  const Tensor& reg = out[std::size_t(regress_)];
  const Tensor& off = out[std::size_t(offsets_)];
  if (heat.shape.size() != 4 || heat.shape[0] != std::int64_t(boxes.size()) || heat.shape[1] != kCocoJoints)
    throw std::runtime_error("MoveNetPose: unexpected output shapes from " + options_.model);
  const int H = int(heat.shape[2]), W = int(heat.shape[3]);
  if (4 * H != S || 4 * W != S)  // MoveNet's stride is 4: another model's file with this input size
    throw std::runtime_error("MoveNetPose: " + options_.model + " gives a " + std::to_string(W) + "x" +
                             std::to_string(H) + " grid, not " + std::to_string(S / 4) + " for input size " +
                             std::to_string(S));
  const std::size_t plane = std::size_t(H) * W;

  std::vector<JointHeatmaps> result(boxes.size());
  for (std::size_t b = 0; b < boxes.size(); ++b) {
    JointHeatmaps& hm = result[b];
    hm.width = W;
    hm.height = H;
    hm.heat.assign(heat.data.begin() + long(b * kCocoJoints * plane),
                   heat.data.begin() + long((b + 1) * kCocoJoints * plane));
    hm.offsets.assign(off.data.begin() + long(b * 2 * kCocoJoints * plane),
                      off.data.begin() + long((b + 1) * 2 * kCocoJoints * plane));
    // Person centre: argmax of centre heat / (distance to the grid centre + 1.8); the joints' coarse
    // locations are the centre plus the regression head (dy, dx per joint) read there.
    const float* c = centre.data.data() + b * plane;
    int best = 0;
    double best_v = -1;
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        const double v = c[y * W + x] / (std::hypot(x - 0.5 * W, y - 0.5 * H) + options_.centre_distance_bias);
        if (v > best_v) {
          best_v = v;
          best = y * W + x;
        }
      }
    const float* r = reg.data.data() + b * 2 * kCocoJoints * plane;
    for (int k = 0; k < kCocoJoints; ++k)
      hm.coarse[k] =
          Eigen::Vector2f(float(best % W) + r[(2 * k + 1) * plane + best], float(best / W) + r[(2 * k) * plane + best]);
    // Cell (gx, gy) ↦ crop px (gx, gy) · S / W (MoveNet: position = (cell + offset) / G) ↦ image px.
    const Eigen::Vector4d& sq = squares[b];
    hm.grid_to_image << (sq[2] - sq[0]) / W, 0, sq[0], 0, (sq[3] - sq[1]) / H, sq[1];
    hm.box = boxes[b];
  }
  return result;
}

}  // namespace edgescene::sensor
