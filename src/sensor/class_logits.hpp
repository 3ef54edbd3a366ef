#pragma once
// A segmentation network's output: C-class logits on a (possibly coarser) grid aligned with the colour
// image. The semantic point cloud samples it bilinearly and applies softmax per point.
#include <cstddef>
#include <vector>

namespace edgescene::sensor {

struct ClassLogits {
  int width = 0, height = 0, num_classes = 0;
  /// num_classes planes of height × width (planar, like a CHW network output).
  std::vector<float> data;
  /// The grid covers the colour image: image px (u, v) ↦ grid ((u + 0.5) · width / image_width − 0.5, …).
  int image_width = 0, image_height = 0;

  bool empty() const { return data.empty(); }
  bool consistent() const { return data.size() == std::size_t(num_classes) * width * height; }
  float* plane(int c) { return data.data() + std::size_t(c) * width * height; }
  const float* plane(int c) const { return data.data() + std::size_t(c) * width * height; }
};

}  // namespace edgescene::sensor
