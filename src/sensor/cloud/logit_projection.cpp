#include "sensor/cloud/logit_projection.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "core/log_prob.hpp"
#include "core/semantic_classes.hpp"
#include "sensor/cloud/parallel.hpp"

namespace edgescene::sensor::cloud {

std::vector<Eigen::Vector2f> project_to_image(std::span<const Eigen::Vector3f> points, const Eigen::Matrix3d& K) {
  const float fx = static_cast<float>(K(0, 0)), fy = static_cast<float>(K(1, 1));
  const float cx = static_cast<float>(K(0, 2)), cy = static_cast<float>(K(1, 2));
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<Eigen::Vector2f> px(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3f& p = points[i];
    px[i] = p.z() > 0 ? Eigen::Vector2f(fx * p.x() / p.z() + cx, fy * p.y() / p.z() + cy) : Eigen::Vector2f(nan, nan);
  }
  return px;
}

std::vector<int> logit_class_map(int num_logit_classes, int num_classes) {
  std::vector<int> m(std::max(0, num_logit_classes));
  if (num_logit_classes == num_classes) {
    for (int c = 0; c < num_classes; ++c) m[c] = c;
  } else if (num_logit_classes == 32 && num_classes == semantic::kNumClasses) {
    for (int c = 0; c < 32; ++c) m[c] = semantic::from_segmentation32(c);
  } else {
    throw std::invalid_argument("segmentation has " + std::to_string(num_logit_classes) + " classes; expected " +
                                std::to_string(num_classes) + " or the 32-class ADE20K remap");
  }
  return m;
}

void project_logits(std::span<const Eigen::Vector2f> pixels, const ClassLogits& L, int C, std::vector<float>& probs,
                    std::vector<int>& argmax, const LogitProjectionOptions& o) {
  const std::size_t n = pixels.size();
  probs.assign(n * C, 1.f / C);
  argmax.assign(n, -1);
  if (L.empty()) return;
  if (!L.consistent() || L.width <= 0 || L.height <= 0 || L.image_width <= 0 || L.image_height <= 0)
    throw std::invalid_argument("project_logits: malformed ClassLogits");
  const std::vector<int> cmap = logit_class_map(L.num_classes, C);
  const int LC = L.num_classes, W = L.width, H = L.height;
  const float sx = static_cast<float>(W) / L.image_width, sy = static_cast<float>(H) / L.image_height;
  const float T = static_cast<float>(o.temperature);
  bool identity = LC == C;
  for (int c = 0; c < LC && identity; ++c) identity = cmap[c] == c;
  // Grid cell of every point inside the image; points are then visited by grid row (a stable counting
  // sort): the 2 × C logit rows a point reads are streamed in order instead of jumping between the
  // planes' rows in the cloud's order (the full-resolution logits do not fit in cache).
  std::vector<std::uint32_t> cell(n, 0), start(std::size_t(H) + 1, 0), order;
  std::vector<float> fx(n), fy(n);
  std::size_t inside = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const float u = pixels[i].x(), v = pixels[i].y();
    if (!(u >= 0 && v >= 0 && u < L.image_width && v < L.image_height)) {  // NaN too
      cell[i] = std::uint32_t(-1);
      continue;
    }
    fx[i] = std::clamp((u + 0.5f) * sx - 0.5f, 0.f, static_cast<float>(W - 1));
    fy[i] = std::clamp((v + 0.5f) * sy - 0.5f, 0.f, static_cast<float>(H - 1));
    cell[i] = static_cast<std::uint32_t>(std::min(static_cast<int>(fy[i]), H - 2 < 0 ? 0 : H - 2));
    ++start[cell[i] + 1];
    ++inside;
  }
  for (int r = 0; r < H; ++r) start[r + 1] += start[r];
  order.resize(inside);
  for (std::size_t i = 0; i < n; ++i)
    if (cell[i] != std::uint32_t(-1)) order[start[cell[i]]++] = static_cast<std::uint32_t>(i);
  // Slices of the row order on `threads` threads: each point's row of probs is written by one thread,
  // computed as in the single-threaded loop.
  auto run_slice = [&](std::size_t k_begin, std::size_t k_end) {
    std::vector<float> l(LC), p(C);
    constexpr std::size_t kAhead = 8;  // points ahead (4, 8, 16 measured alike); a point is ~2 × C cache misses
    for (std::size_t k = k_begin; k < k_end; ++k) {
      if (k + kAhead < k_end) {
        const std::uint32_t a = order[k + kAhead];
        const std::size_t ia = std::size_t(cell[a]) * W + static_cast<std::size_t>(fx[a]);
        for (int c = 0; c < LC; ++c) {
          __builtin_prefetch(L.plane(c) + ia);
          __builtin_prefetch(L.plane(c) + ia + W);
        }
      }
      const std::uint32_t i = order[k];
      const float gx = fx[i], gy = fy[i];
      const int x0 = std::min(static_cast<int>(gx), W - 2 < 0 ? 0 : W - 2), y0 = static_cast<int>(cell[i]);
      const int x1 = std::min(x0 + 1, W - 1), y1 = std::min(y0 + 1, H - 1);
      const float ax = gx - x0, ay = gy - y0;
      const float w00 = (1 - ax) * (1 - ay), w10 = ax * (1 - ay), w01 = (1 - ax) * ay, w11 = ax * ay;
      const std::size_t i00 = std::size_t(y0) * W + x0, i10 = std::size_t(y0) * W + x1;
      const std::size_t i01 = std::size_t(y1) * W + x0, i11 = std::size_t(y1) * W + x1;
      float lmax = -std::numeric_limits<float>::infinity();
      for (int c = 0; c < LC; ++c) {
        const float* P = L.plane(c);
        l[c] = w00 * P[i00] + w10 * P[i10] + w01 * P[i01] + w11 * P[i11];
        lmax = std::max(lmax, l[c]);
      }
      if (!std::isfinite(lmax)) continue;  // non-finite logits: keep uniform
      float sum = 0;
      if (identity) {
        // Same values as the general branch (0 + e = e), but the exp loop has no scatter: it vectorises.
        for (int c = 0; c < LC; ++c) p[c] = fast_exp(T * (l[c] - lmax));
        for (int c = 0; c < LC; ++c) sum += p[c];  // same summation order
      } else {
        std::fill(p.begin(), p.end(), 0.f);
        for (int c = 0; c < LC; ++c) {
          const float e = fast_exp(T * (l[c] - lmax));
          p[cmap[c]] += e;
          sum += e;
        }
      }
      float* row = probs.data() + i * C;
      for (int c = 0; c < C; ++c) row[c] = p[c] / sum;  // apart from the argmax: vectorises
      int best = 0;
      for (int c = 1; c < C; ++c)
        if (row[c] > row[best]) best = c;
      argmax[i] = best;
    }
  };
  const int threads = thread_count(o.threads, order.size(), 2048);
  run_slices(threads, [&](int t) { run_slice(order.size() * t / threads, order.size() * (t + 1) / threads); });
}

}  // namespace edgescene::sensor::cloud
