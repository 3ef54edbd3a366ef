#include "sensor/cloud/euclidean_cluster.hpp"
#include "sensor/cloud/squared_distance.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace edgescene::sensor::cloud {
namespace {

// The membership test d² < r² decides exactly as the KD-tree (nanoflann) this replaced.
inline float dist2(const Eigen::Vector3f& a, const Eigen::Vector3f& b) { return squared_distance(a, b); }

constexpr std::size_t kMaxCells = std::size_t(1) << 21;  // dense grid cap (8 MB of offsets); the cell grows beyond

}  // namespace

double ClusterTolerance::at(double range) const { return std::max(min_tolerance, rad_per_px * range) * factor; }

std::vector<std::uint32_t> grow_cluster(std::span<const Eigen::Vector3f> points, std::uint32_t seed,
                                        const ClusterTolerance& tol) {
  std::vector<std::uint32_t> out;
  const std::size_t n = points.size();
  if (seed >= n) return out;
  if (!points[seed].allFinite()) return {seed};  // no distance to it is below any radius
  // Uniform grid with cells ≥ the largest radius (tolerance grows with range): every point within a
  // radius lies in the 3 × 3 × 3 cells around the query. A box's points are a few thousand, so this
  // replaces a KD-tree build + radius queries by a counting sort and a fixed neighbourhood.
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  float max_range = 0;
  for (const Eigen::Vector3f& p : points) {
    if (!p.allFinite()) continue;
    lo = lo.cwiseMin(p.cast<double>());
    hi = hi.cwiseMax(p.cast<double>());
    max_range = std::max(max_range, p.norm());
  }
  // Margin so that rounding in the cell index can't put a point within the radius two cells away.
  double h = tol.at(max_range) * (1 + 1e-4);
  if (!(h > 0)) h = 1e-3;
  std::array<std::int64_t, 3> dim{};
  while (true) {
    double total = 1;
    for (int a = 0; a < 3; ++a) total *= std::floor((hi[a] - lo[a]) / h) + 3;  // one padding cell each side
    if (total <= static_cast<double>(kMaxCells)) break;
    h *= 2;
  }
  for (int a = 0; a < 3; ++a) dim[a] = static_cast<std::int64_t>(std::floor((hi[a] - lo[a]) / h)) + 3;
  const double inv_h = 1.0 / h;
  auto cell_of = [&](const Eigen::Vector3f& p) {
    std::int64_t id = 0;
    for (int a = 2; a >= 0; --a) {
      const auto c =
          std::min<std::int64_t>(static_cast<std::int64_t>((static_cast<double>(p[a]) - lo[a]) * inv_h), dim[a] - 3);
      id = id * dim[a] + c + 1;
    }
    return static_cast<std::size_t>(id);
  };
  const std::size_t ncells = static_cast<std::size_t>(dim[0] * dim[1] * dim[2]);
  std::vector<std::uint32_t> begin(ncells + 1, 0), cell(n, 0), sorted;
  std::size_t finite = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (points[i].allFinite()) ++begin[cell[i] = static_cast<std::uint32_t>(cell_of(points[i]))], ++finite;
  for (std::size_t c = 1; c < ncells; ++c) begin[c] += begin[c - 1];
  begin[ncells] = static_cast<std::uint32_t>(finite);
  sorted.resize(finite);
  for (std::size_t i = n; i-- > 0;)
    if (points[i].allFinite()) sorted[--begin[cell[i]]] = static_cast<std::uint32_t>(i);
  std::array<std::int64_t, 27> block{};
  int b = 0;
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) block[b++] = (std::int64_t(dz) * dim[1] + dy) * dim[0] + dx;
  std::vector<char> in(n, 0);
  std::vector<std::uint32_t> frontier{seed};
  in[seed] = 1;
  while (!frontier.empty()) {
    const std::uint32_t i = frontier.back();
    frontier.pop_back();
    out.push_back(i);
    const double r = tol.at(points[i].norm());
    const float r2 = static_cast<float>(r * r);  // as the radius search took it
    const Eigen::Vector3f& q = points[i];
    const std::int64_t c = static_cast<std::int64_t>(cell[i]);
    for (const std::int64_t off : block) {
      const std::size_t cc = static_cast<std::size_t>(c + off);
      for (std::uint32_t m = begin[cc], e = begin[cc + 1]; m < e; ++m) {
        const std::uint32_t j = sorted[m];
        if (!in[j] && dist2(q, points[j]) < r2) in[j] = 1, frontier.push_back(j);
      }
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace edgescene::sensor::cloud
