#include "sensor/cloud/grid_knn.hpp"
#include "sensor/cloud/squared_distance.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>

#include "sensor/cloud/parallel.hpp"
#include "sensor/cloud/point_kdtree.hpp"

namespace edgescene::sensor::cloud {
namespace {

constexpr int kMaxNeighbours = 63;
constexpr float kInf = std::numeric_limits<float>::infinity();
// Lower bounds are shrunk by this factor so that float rounding of a distance (≈1e−7 relative) can
// never make a skipped point closer than the bound said: skipping stays exact.
constexpr double kSlack = 1.0 - 1e-5;

// The k smallest squared distances seen so far, ascending.
struct TopK {
  int k = 0, n = 0;
  std::array<float, kMaxNeighbours> d2{};
  float worst() const { return n < k ? kInf : d2[k - 1]; }
  void push(float v) {  // caller checked v < worst()
    int i = n < k ? n++ : k - 1;
    while (i > 0 && d2[i - 1] > v) {
      d2[i] = d2[i - 1];
      --i;
    }
    d2[i] = v;
  }
  // The k smallest of c[0 .. m), m ≥ k, ascending, without data-dependent branches: each value
  // ripples through the k slots (a slot keeps the smaller, passes the larger on). The outlier
  // filter's k = 9 has its own instance, whose slots stay in registers; its first k values only need
  // the slots filled so far (slot i is still +∞ for value i): 36 instead of 81 min/max pairs.
  template <int Kc>
  void ripple(const float* c, std::size_t m) {
    std::array<float, Kc> r;
    r.fill(kInf);
#pragma GCC unroll 9
    for (int i = 0; i < Kc; ++i) {
      float v = c[i];
#pragma GCC unroll 9
      for (int s = 0; s <= i; ++s) {
        const float lo = std::min(r[s], v);
        v = std::max(r[s], v);
        r[s] = lo;
      }
    }
    for (std::size_t i = Kc; i < m; ++i) {
      float v = c[i];
      for (int s = 0; s < Kc; ++s) {
        const float lo = std::min(r[s], v);
        v = std::max(r[s], v);
        r[s] = lo;
      }
    }
    std::copy(r.begin(), r.end(), d2.begin());
  }
  void select(const float* c, std::size_t m) {
    n = k;
    if (k == 9) return ripple<9>(c, m);
    std::fill(d2.begin(), d2.begin() + k, kInf);
    for (std::size_t i = 0; i < m; ++i) {
      float v = c[i];
      for (int s = 0; s < k; ++s) {
        const float lo = std::min(d2[s], v);
        v = std::max(d2[s], v);
        d2[s] = lo;
      }
    }
  }
  float mean_distance() const {  // ascending sum, as the KD-tree version (bit-identical)
    float s = 0;
    for (int i = 0; i < n; ++i) s += std::sqrt(d2[i]);
    return n ? s / n : 0.f;
  }
};

// Copies the values of d[0 .. n) below t to out (order kept) and returns their count, branch-free.
inline std::size_t compress(const float* __restrict d, std::size_t n, float t, float* __restrict out) {
  std::size_t m = 0;
#pragma GCC unroll 4
  for (std::size_t i = 0; i < n; ++i) {
    out[m] = d[i];
    m += d[i] < t;
  }
  return m;
}

// First threshold: the previous query's squared k-th distance × this (measured on the bench frame).
constexpr float kGuess = 1.3f;

struct Offset {
  std::int64_t delta;  // linear cell offset
  int dx, dy, dz;      // in [−R, R]
  int g;               // Σ max(|d| − 1, 0)²: lower bound of the distance in cells², for any query in its cell
};

// The membership test d² < r² decides exactly as the KD-tree (nanoflann) this replaced.
inline float dist2(const Eigen::Vector3f& a, const Eigen::Vector3f& b) { return squared_distance(a, b); }

}  // namespace

std::vector<float> knn_mean_distances(std::span<const Eigen::Vector3f> points, int neighbours, const GridKnnOptions& o,
                                      GridKnnStats* out_stats) {
  GridKnnStats st;
  const std::size_t n = points.size();
  std::vector<float> mean(n, kInf);
  // Bounding box of the finite points.
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  std::size_t finite = 0;
  for (const Eigen::Vector3f& p : points) {
    if (!p.allFinite()) {
      ++st.non_finite;
      continue;
    }
    ++finite;
    lo = lo.cwiseMin(p.cast<double>());
    hi = hi.cwiseMax(p.cast<double>());
  }
  const int K = static_cast<int>(std::min<std::size_t>(std::clamp(neighbours, 0, kMaxNeighbours), finite ? finite - 1 : 0));
  if (K == 0) {
    for (std::size_t i = 0; i < n; ++i)
      if (points[i].allFinite()) mean[i] = 0;
    if (out_stats) *out_stats = st;
    return mean;
  }
  // Grid: the requested cell, doubled until the padded box fits max_cells.
  const int R = std::clamp(o.max_ring, 1, 16);
  double h = o.cell > 0 ? o.cell : 0.05;
  std::array<std::int64_t, 3> raw{}, dim{};
  while (true) {
    double total = 1;
    for (int a = 0; a < 3; ++a) {
      const double cells = std::floor((hi[a] - lo[a]) / h) + 1;
      total *= cells + 2 * R;
      raw[a] = cells < 1e9 ? static_cast<std::int64_t>(cells) : std::int64_t(1e9);
    }
    if (total <= static_cast<double>(std::max<std::size_t>(o.max_cells, 1024))) break;
    h *= 2;
  }
  for (int a = 0; a < 3; ++a) dim[a] = raw[a] + 2 * R;
  const std::size_t ncells = static_cast<std::size_t>(dim[0] * dim[1] * dim[2]);
  st.cell = h;
  st.cells = ncells;
  const double inv_h = 1.0 / h;
  auto cell_of = [&](const Eigen::Vector3f& p, std::array<double, 3>* frac) {
    std::int64_t id = 0;
    for (int a = 2; a >= 0; --a) {
      const double f = (static_cast<double>(p[a]) - lo[a]) * inv_h;
      const std::int64_t c = std::min<std::int64_t>(static_cast<std::int64_t>(f), raw[a] - 1);
      if (frac) (*frac)[a] = std::clamp(f - static_cast<double>(c), 0.0, 1.0);
      id = id * dim[a] + (c + R);
    }
    return static_cast<std::size_t>(id);
  };
  // Counting sort of the finite points by cell: begin[c] .. begin[c + 1] after the reverse scatter.
  std::vector<std::uint32_t> begin(ncells + 1, 0);
  std::vector<std::uint32_t> cell(n);
  for (std::size_t i = 0; i < n; ++i)
    if (points[i].allFinite()) ++begin[cell[i] = static_cast<std::uint32_t>(cell_of(points[i], nullptr))];
  for (std::size_t c = 1; c < ncells; ++c) begin[c] += begin[c - 1];
  begin[ncells] = static_cast<std::uint32_t>(finite);
  std::vector<Eigen::Vector3f> sorted(finite);
  std::vector<std::uint32_t> original(finite);
  for (std::size_t i = n; i-- > 0;)
    if (points[i].allFinite()) {
      const std::uint32_t pos = --begin[cell[i]];
      sorted[pos] = points[i];
      original[pos] = static_cast<std::uint32_t>(i);
    }
  // The cube of cells within R, by lower bound; a cell outside the cube is ≥ R cells away, so a bound
  // is capped at R² (stopping on it stays exact for the cells outside).
  std::vector<Offset> offsets;
  for (int dz = -R; dz <= R; ++dz)
    for (int dy = -R; dy <= R; ++dy)
      for (int dx = -R; dx <= R; ++dx) {
        auto m = [](int d) { return std::max(std::abs(d) - 1, 0); };
        const int g = m(dx) * m(dx) + m(dy) * m(dy) + m(dz) * m(dz);
        offsets.push_back({(std::int64_t(dz) * dim[1] + dy) * dim[0] + dx, dx, dy, dz, std::min(g, R * R)});
      }
  // Nearest first; within a bound, the centre cell, then faces, edges, corners: close candidates come
  // early, the k-th distance drops fast and more cells are skipped by their tight bound.
  auto l2 = [](const Offset& a) { return a.dx * a.dx + a.dy * a.dy + a.dz * a.dz; };
  std::stable_sort(offsets.begin(), offsets.end(),
                   [&](const Offset& a, const Offset& b) { return a.g != b.g ? a.g < b.g : l2(a) < l2(b); });
  const float h2 = static_cast<float>(h * h * kSlack * kSlack);
  std::vector<std::int64_t> block;
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) block.push_back((std::int64_t(dz) * dim[1] + dy) * dim[0] + dx);
  // Centre, faces, edges, corners: near candidates first keep the insertions into `top` few.
  std::stable_sort(block.begin(), block.end(), [&](std::int64_t a, std::int64_t b) {
    auto l1 = [&](std::int64_t o) {
      const std::int64_t z = (o + dim[0] * dim[1] + dim[0] + 1) / (dim[0] * dim[1]) - 1;
      const std::int64_t rest = o - z * dim[0] * dim[1];
      const std::int64_t y = (rest + dim[0] + 1) / dim[0] - 1;
      return std::abs(z) + std::abs(y) + std::abs(rest - y * dim[0]);
    };
    return l1(a) < l1(b);
  });
  // One slice of the queries (whole cells of the sorted order), with its own scratch state: slices
  // write disjoint entries of `mean` and compute each exactly as a single thread would.
  auto run_slice = [&](std::uint32_t slice_begin, std::uint32_t slice_end, GridKnnStats& st) {
    // Lazily built fallback for queries whose neighbours lie beyond the ring.
    std::optional<PointSpanAdaptor> adaptor;
    std::unique_ptr<PointKdTree> tree;
    std::array<std::array<float, 33>, 3> gap2{};  // per axis, per offset d + R: squared distance to that cell slab
    TopK top;
    top.k = K;
    // One query, cells nearest-bound first (the exact general path): fills `top`.
    auto search = [&](std::uint32_t j) {
      const Eigen::Vector3f& q = sorted[j];
      std::array<double, 3> frac{};
      const std::size_t c = cell_of(q, &frac);
      for (int a = 0; a < 3; ++a)
        for (int d = -R; d <= R; ++d) {
          const double g = d > 0 ? d - frac[a] : (d < 0 ? frac[a] - d - 1 : 0.0);
          gap2[a][d + R] = static_cast<float>(g * g) * h2;
        }
      top.n = 0;
      bool done = false;
      for (const Offset& off : offsets) {
        float worst = top.worst();
        if (static_cast<float>(off.g) * h2 >= worst) {
          done = true;
          break;
        }
        if (gap2[0][off.dx + R] + gap2[1][off.dy + R] + gap2[2][off.dz + R] >= worst) continue;
        const std::size_t cc = static_cast<std::size_t>(static_cast<std::int64_t>(c) + off.delta);
        for (std::uint32_t m = begin[cc], e = begin[cc + 1]; m < e; ++m) {
          if (m == j) continue;
          const float d2 = dist2(q, sorted[m]);
          if (d2 < worst) {
            top.push(d2);
            worst = top.worst();
          }
        }
      }
      // Beyond the cube (isolated points): whole shells of cells at Chebyshev distance r > R, clipped to
      // the grid; after shell r every unvisited cell is ≥ r cells away. Past max_shell, the KD-tree.
      const int max_shell = std::max(R, o.max_shell);
      int r = R;
      if (!done && top.worst() > static_cast<float>(r * r) * h2) ++st.shells;
      while (!done && top.worst() > static_cast<float>(r * r) * h2 && r < max_shell) {
        ++r;
        const std::array<std::int64_t, 3> cc3{static_cast<std::int64_t>(c % dim[0]),
                                              static_cast<std::int64_t>((c / dim[0]) % dim[1]),
                                              static_cast<std::int64_t>(c / (dim[0] * dim[1]))};
        auto lo_of = [&](int a) { return std::max<std::int64_t>(cc3[a] - r, R); };
        auto hi_of = [&](int a) { return std::min<std::int64_t>(cc3[a] + r, dim[a] - 1 - R); };
        for (std::int64_t z = lo_of(2); z <= hi_of(2); ++z)
          for (std::int64_t y = lo_of(1); y <= hi_of(1); ++y) {
            const bool face = std::abs(z - cc3[2]) == r || std::abs(y - cc3[1]) == r;
            auto scan = [&](std::int64_t x) {
              const std::size_t cell_id = static_cast<std::size_t>((z * dim[1] + y) * dim[0] + x);
              for (std::uint32_t m = begin[cell_id], e = begin[cell_id + 1]; m < e; ++m) {
                const float d2 = dist2(q, sorted[m]);
                if (d2 < top.worst()) top.push(d2);
              }
            };
            const std::int64_t x0 = lo_of(0), x1 = hi_of(0);
            if (face) {
              for (std::int64_t x = x0; x <= x1; ++x) scan(x);
            } else {
              if (cc3[0] - r >= x0) scan(cc3[0] - r);
              if (cc3[0] + r <= x1) scan(cc3[0] + r);
            }
          }
      }
      if (!done && top.worst() > static_cast<float>(r * r) * h2) {
        // Still not settled within max_shell cells: exact KD-tree query, k + 1 including the point itself.
        ++st.fallback;
        if (!tree) {
          adaptor.emplace(PointSpanAdaptor{sorted});
          tree = std::make_unique<PointKdTree>(3, *adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(16));
          tree->buildIndex();
        }
        std::array<std::uint32_t, kMaxNeighbours + 1> idx;
        std::array<float, kMaxNeighbours + 1> d2;
        nanoflann::KNNResultSet<float, std::uint32_t> rs(K + 1);
        rs.init(idx.data(), d2.data());
        tree->findNeighbors(rs, q.data(), nanoflann::SearchParams(32, 0, false));
        int taken = 0;
        for (std::size_t i = 0; i < rs.size() && taken < K; ++i)
          if (idx[i] != j) top.d2[taken++] = d2[i];
        top.n = taken;
      }
    };
    // Fast path, batched per cell: the points of the 3 × 3 × 3 cells around a cell are gathered once
    // (structure of arrays) and every query of that cell scans them in one vectorisable loop. The
    // result is exact when the k-th distance is within the query's distance to the outside of that
    // block, (1 + min(frac, 1 − frac)) cells; otherwise the query takes the general path above.
    std::vector<float> bx, by, bz, bd, bc;
    float guess = kInf;
    for (std::uint32_t j0 = slice_begin; j0 < slice_end;) {
      const std::size_t c = cell[original[j0]];
      const std::uint32_t j1 = begin[c + 1];
      std::size_t nb = 0;
      for (const std::int64_t off : block) {
        const std::size_t cc = static_cast<std::size_t>(static_cast<std::int64_t>(c) + off);
        nb += begin[cc + 1] - begin[cc];
      }
      if (bx.size() < nb) bx.resize(nb), by.resize(nb), bz.resize(nb), bd.resize(nb), bc.resize(nb);
      float* __restrict X = bx.data();
      float* __restrict Y = by.data();
      float* __restrict Z = bz.data();
      float* __restrict D = bd.data();
      float* __restrict Cn = bc.data();
      std::uint32_t self0 = 0, w = 0;
      for (const std::int64_t off : block) {
        const std::size_t cc = static_cast<std::size_t>(static_cast<std::int64_t>(c) + off);
        if (off == 0) self0 = w;
        for (std::uint32_t m = begin[cc], e = begin[cc + 1]; m < e; ++m, ++w) {
          X[w] = sorted[m].x();
          Y[w] = sorted[m].y();
          Z[w] = sorted[m].z();
        }
      }
      for (std::uint32_t j = j0; j < j1; ++j) {
        const float qx = sorted[j].x(), qy = sorted[j].y(), qz = sorted[j].z();
        for (std::size_t m = 0; m < nb; ++m) {  // same operation order as dist2(); vectorised
          float r = 0;
          const float d0 = qx - X[m], d1 = qy - Y[m], d2 = qz - Z[m];
          r += d0 * d0;
          r += d1 * d1;
          r += d2 * d2;
          D[m] = r;
        }
        D[self0 + (j - j0)] = kInf;  // not its own neighbour (by index: duplicates stay neighbours)
        std::array<double, 3> frac{};
        cell_of(sorted[j], &frac);
        double margin = 1;
        for (int a = 0; a < 3; ++a) margin = std::min(margin, std::min(frac[a], 1 - frac[a]));
        // Candidates beyond `inside` could only matter when the block does not settle the query.
        const float inside = static_cast<float>((1 + margin) * (1 + margin)) * h2;
        // Branch-free selection (data-dependent branches mispredicted on most candidates and were most
        // of the time): the candidates below t are compacted, then rippled through k sorted slots.
        // t = the previous query's k-th distance × kGuess when below `inside` (neighbouring queries
        // have similar k-th distances), else `inside`; with ≥ k candidates below t the k smallest
        // are exactly those of the block below `inside`, whatever t was.
        float t = std::min(inside, guess);
        std::size_t nc = compress(D, nb, t, Cn);
        if (nc < static_cast<std::size_t>(K) && t < inside) nc = compress(D, nb, t = inside, Cn);
        if (nc < static_cast<std::size_t>(K)) {
          ++st.general;
          search(j);
        } else {
          top.select(Cn, nc);
        }
        guess = top.worst() * kGuess;
        mean[original[j]] = top.mean_distance();
      }
      j0 = j1;
    }
  };
  // Slices of about equal query counts, cut at cell boundaries.
  const int T = thread_count(o.threads, finite, 2048);
  std::vector<std::uint32_t> cut(T + 1, static_cast<std::uint32_t>(finite));
  cut[0] = 0;
  for (int t = 1; t < T; ++t) {
    std::uint32_t j = std::max(cut[t - 1], static_cast<std::uint32_t>(finite * t / T));
    while (j > 0 && j < finite && cell[original[j]] == cell[original[j - 1]]) ++j;
    cut[t] = j;
  }
  std::vector<GridKnnStats> slice_stats(T);
  run_slices(T, [&](int t) { run_slice(cut[t], cut[t + 1], slice_stats[t]); });
  for (const GridKnnStats& s : slice_stats) {
    st.general += s.general;
    st.shells += s.shells;
    st.fallback += s.fallback;
  }
  st.threads = T;
  if (out_stats) *out_stats = st;
  return mean;
}

}  // namespace edgescene::sensor::cloud
