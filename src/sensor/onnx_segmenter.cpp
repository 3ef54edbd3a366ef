#include "sensor/onnx_segmenter.hpp"

#include <opencv2/imgproc.hpp>

#include <stdexcept>

#include "sensor/image_tensor.hpp"

namespace edgescene::sensor {

OnnxSegmenter::OnnxSegmenter(OnnxSegmenterOptions options) : options_(std::move(options)) {
  if (options_.input_width <= 0 || options_.input_height <= 0)
    throw std::invalid_argument("OnnxSegmenter: input size must be positive");
  engine_ = make_inference_engine(options_.model, options_.engine);
}

OnnxSegmenter::~OnnxSegmenter() = default;

ClassLogits OnnxSegmenter::segment(const SensorFrame& frame, const Detections&) {
  const ImageU8& rgb = frame.rgb;
  if (rgb.empty() || !rgb.consistent() || rgb.channels != 3)
    throw std::invalid_argument("OnnxSegmenter: empty or non-RGB image");
  const int W = options_.input_width, H = options_.input_height;
  cv::Mat resized;
  const cv::Mat src = as_mat(rgb);
  if (src.cols == W && src.rows == H)
    resized = src;
  else
    cv::resize(src, resized, cv::Size(W, H), 0, 0, cv::INTER_LINEAR);
  Tensor in;
  in.shape = options_.input_nchw ? std::vector<std::int64_t>{1, 3, H, W} : std::vector<std::int64_t>{1, H, W, 3};
  in.data.resize(std::size_t(3) * W * H);
  const std::size_t plane = std::size_t(W) * H;
  for (int y = 0; y < H; ++y) {
    const std::uint8_t* row = resized.ptr<std::uint8_t>(y);
    for (int x = 0; x < W; ++x)
      for (int c = 0; c < 3; ++c) {
        const float v = (static_cast<float>(row[3 * x + c]) - options_.mean[c]) * options_.scale[c];
        const std::size_t i = std::size_t(y) * W + x;
        in.data[options_.input_nchw ? c * plane + i : 3 * i + c] = v;
      }
  }
  const std::vector<Tensor> out = engine_->run(in);
  if (options_.output_index < 0 || options_.output_index >= static_cast<int>(out.size()))
    throw std::runtime_error("OnnxSegmenter: " + options_.model + " has no output " +
                             std::to_string(options_.output_index));
  const Tensor& t = out[std::size_t(options_.output_index)];
  if (t.shape.size() != 4 || t.shape[0] != 1)
    throw std::runtime_error("OnnxSegmenter: " + options_.model + ": logits must be 1 × C × H × W (or 1 × H × W × C)");
  ClassLogits L;
  L.num_classes = static_cast<int>(options_.output_nchw ? t.shape[1] : t.shape[3]);
  L.height = static_cast<int>(options_.output_nchw ? t.shape[2] : t.shape[1]);
  L.width = static_cast<int>(options_.output_nchw ? t.shape[3] : t.shape[2]);
  L.image_width = rgb.width;
  L.image_height = rgb.height;
  if (L.num_classes <= 0 || L.width <= 0 || L.height <= 0 ||
      t.size() != std::size_t(L.num_classes) * L.width * L.height)
    throw std::runtime_error("OnnxSegmenter: " + options_.model + ": inconsistent logits tensor");
  if (options_.output_nchw) {
    L.data = t.data;
  } else {
    L.data.resize(t.size());
    const std::size_t P = std::size_t(L.width) * L.height;
    for (std::size_t i = 0; i < P; ++i)
      for (int c = 0; c < L.num_classes; ++c) L.data[c * P + i] = t.data[i * L.num_classes + c];
  }
  return L;
}

}  // namespace edgescene::sensor
