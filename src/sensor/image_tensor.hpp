#pragma once
// Internal to the sensor's .cpp files (includes OpenCV): the Image ↔ cv::Mat view and packing of
// network inputs.
#include <opencv2/core.hpp>

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/image.hpp"
#include "sensor/inference_engine.hpp"

namespace edgescene::sensor {

/// Index of the output called `name` among a model's outputs; a clear error naming the model when absent.
inline int output_index(const std::vector<std::string>& names, const std::string& name, const std::string& model) {
  const auto it = std::find(names.begin(), names.end(), name);
  if (it == names.end())
    throw std::runtime_error(model + ": no output named '" + name + "' (re-run scripts/fetch_models)");
  return int(it - names.begin());
}

/// A cv::Mat header over the image's pixels (no copy; RGB stays RGB).
inline cv::Mat as_mat(const ImageU8& image) {
  return cv::Mat(image.height, image.width, CV_8UC(image.channels), const_cast<std::uint8_t*>(image.data.data()));
}

/// N same-size 8-bit 3-channel images → one float NHWC tensor of their 0..255 values.
inline Tensor nhwc_tensor(const std::vector<cv::Mat>& images) {
  Tensor t;
  if (images.empty()) return t;
  const int h = images[0].rows, w = images[0].cols;
  t.shape = {std::int64_t(images.size()), h, w, 3};
  t.data.resize(images.size() * std::size_t(h) * w * 3);
  float* out = t.data.data();
  for (const cv::Mat& m : images)
    for (int y = 0; y < h; ++y) {
      const std::uint8_t* row = m.ptr<std::uint8_t>(y);
      for (int i = 0; i < w * 3; ++i) *out++ = row[i];
    }
  return t;
}

}  // namespace edgescene::sensor
