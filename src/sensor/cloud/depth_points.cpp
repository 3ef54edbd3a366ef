#include "sensor/cloud/depth_points.hpp"

#include <cmath>
#include <stdexcept>

#include "sensor/cloud/parallel.hpp"

namespace edgescene::sensor::cloud {
namespace {

inline bool valid(float z, float lo, float hi) { return z > lo && z < hi; }  // also rejects NaN

}  // namespace

DepthPoints depth_to_points(const DepthImage& depth, const Eigen::Matrix3d& K, const DepthPointsOptions& o) {
  if (!depth.consistent() || depth.channels != 1) throw std::invalid_argument("depth_to_points: malformed depth image");
  DepthPoints out;
  const float ifx = static_cast<float>(1.0 / K(0, 0)), ify = static_cast<float>(1.0 / K(1, 1));
  const float cx = static_cast<float>(K(0, 2)), cy = static_cast<float>(K(1, 2));
  const float lo = static_cast<float>(o.min_depth), hi = static_cast<float>(o.max_depth);
  const int T = thread_count(o.threads, depth.data.size(), std::size_t(1) << 17);
  // Bands of rows; with several, each band's valid pixels are counted first so that every band writes
  // its points at their single-threaded place (no compaction afterwards).
  std::vector<int> row(T + 1);
  for (int t = 0; t <= T; ++t) row[t] = depth.height * t / T;
  std::vector<std::size_t> at(T + 1, 0);
  if (T > 1) {
    run_slices(T, [&](int t) {
      std::size_t n = 0;
      const float* d = depth.data.data() + std::size_t(row[t]) * depth.width;
      const float* e = depth.data.data() + std::size_t(row[t + 1]) * depth.width;
      for (; d < e; ++d) n += valid(*d, lo, hi);
      at[t + 1] = n;
    });
    for (int t = 0; t < T; ++t) at[t + 1] += at[t];
  }
  // Sized for every pixel (one band) or the counted points, and trimmed after: a plain store per point
  // (emplace_back's capacity test and Eigen's constructor were a third of this stage's instructions).
  out.points.resize(T > 1 ? at[T] : depth.data.size());
  std::vector<std::size_t> written(T, 0);
  run_slices(T, [&](int t) {
    Eigen::Vector3f* const first = out.points.data() + at[t];
    Eigen::Vector3f* dst = first;
    for (int v = row[t]; v < row[t + 1]; ++v) {
      const float* r = depth.data.data() + std::size_t(v) * depth.width;
      const float yn = (static_cast<float>(v) - cy) * ify;
      for (int u = 0; u < depth.width; ++u) {
        const float z = r[u];
        if (!valid(z, lo, hi)) continue;
        *dst++ = Eigen::Vector3f((static_cast<float>(u) - cx) * ifx * z, yn * z, z);
      }
    }
    written[t] = static_cast<std::size_t>(dst - first);
  });
  std::size_t total = 0;
  for (std::size_t w : written) total += w;
  out.points.resize(total);
  out.invalid = depth.data.size() - total;
  return out;
}

}  // namespace edgescene::sensor::cloud
