#pragma once
// A plain interleaved image: what sensors, the simulator and tests pass around without OpenCV in the
// interface (OpenCV stays inside the .cpp files that need it).
#include <cstdint>
#include <vector>

namespace edgescene {

template <class T>
struct Image {
  int width = 0, height = 0, channels = 1;
  std::vector<T> data;  ///< row-major, channels interleaved: data[(y * width + x) * channels + c]

  Image() = default;
  Image(int w, int h, int c = 1, T fill = T{}) : width(w), height(h), channels(c), data(std::size_t(w) * h * c, fill) {}
  bool empty() const { return width <= 0 || height <= 0 || data.empty(); }
  bool consistent() const { return data.size() == std::size_t(width) * height * channels; }
  T& at(int x, int y, int c = 0) { return data[(std::size_t(y) * width + x) * channels + c]; }
  const T& at(int x, int y, int c = 0) const { return data[(std::size_t(y) * width + x) * channels + c]; }
};

using ImageU8 = Image<std::uint8_t>;  ///< RGB (3 channels, R first) or grey / thermal (1 channel)
using DepthImage = Image<float>;      ///< metres along the optical axis; 0 or non-finite = invalid

}  // namespace edgescene
