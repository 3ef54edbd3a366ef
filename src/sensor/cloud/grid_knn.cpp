#include "sensor/cloud/grid_knn.hpp"
#include "sensor/cloud/squared_distance.hpp"
#include "sensor/cloud/top_k.hpp"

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

using knn_detail::compress;
using knn_detail::kInf;
using knn_detail::kMaxNeighbours;
using knn_detail::TopK;

// Lower bounds are shrunk by this factor so that float rounding of a distance (≈1e−7 relative) can
// never make a skipped point closer than the bound said: skipping stays exact.
constexpr double kSlack = 1.0 - 1e-5;

// First threshold: the previous query's squared k-th distance × this (measured on the bench frame).
constexpr float kGuess = 1.3f;

struct Offset {
  std::int64_t delta;  // linear cell offset
  int dx, dy, dz;      // in [−R, R]
  int g;               // Σ max(|d| − 1, 0)²: lower bound of the distance in cells², for any query in its cell
};

// The membership test d² < r² decides exactly as the KD-tree (nanoflann) this replaced.
inline float dist2(const Eigen::Vector3f& a, const Eigen::Vector3f& b) { return squared_distance(a, b); }

// The finite points' bounding box and count.
struct FiniteBox {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  std::size_t finite = 0;
};
FiniteBox finite_box(std::span<const Eigen::Vector3f> points, GridKnnStats& st) {
  FiniteBox box;
  for (const Eigen::Vector3f& p : points) {
    if (!p.allFinite()) {
      ++st.non_finite;
      continue;
    }
    ++box.finite;
    box.lo = box.lo.cwiseMin(p.cast<double>());
    box.hi = box.hi.cwiseMax(p.cast<double>());
  }
  return box;
}

// A dense grid of cubic cells over the box, padded by R cells on every side (so that the cube of cells
// within R of any occupied cell stays inside the grid).
struct CellGrid {
  Eigen::Vector3d lo;
  int R = 1;                          ///< GridKnnOptions::max_ring, clamped
  double h = 0, inv_h = 0;            ///< cell edge (m) and its inverse
  std::array<std::int64_t, 3> raw{};  ///< cells per axis over the box
  std::array<std::int64_t, 3> dim{};  ///< raw + 2R
  std::size_t ncells = 0;
  // The cell of p (linear id in the padded grid) and, when asked, p's fractional position in it per axis.
  std::size_t cell_of(const Eigen::Vector3f& p, std::array<double, 3>* frac) const {
    std::int64_t id = 0;
    for (int a = 2; a >= 0; --a) {
      const double f = (static_cast<double>(p[a]) - lo[a]) * inv_h;
      const std::int64_t c = std::min<std::int64_t>(static_cast<std::int64_t>(f), raw[a] - 1);
      if (frac) (*frac)[a] = std::clamp(f - static_cast<double>(c), 0.0, 1.0);
      id = id * dim[a] + (c + R);
    }
    return static_cast<std::size_t>(id);
  }
};

// The requested cell, doubled until the padded box fits max_cells.
CellGrid make_grid(const FiniteBox& box, const GridKnnOptions& o) {
  CellGrid grid;
  grid.lo = box.lo;
  grid.R = std::clamp(o.max_ring, 1, 16);
  double h = o.cell > 0 ? o.cell : 0.05;
  while (true) {
    double total = 1;
    for (int a = 0; a < 3; ++a) {
      const double cells = std::floor((box.hi[a] - box.lo[a]) / h) + 1;
      total *= cells + 2 * grid.R;
      grid.raw[a] = cells < 1e9 ? static_cast<std::int64_t>(cells) : std::int64_t(1e9);
    }
    if (total <= static_cast<double>(std::max<std::size_t>(o.max_cells, 1024))) break;
    h *= 2;
  }
  for (int a = 0; a < 3; ++a) grid.dim[a] = grid.raw[a] + 2 * grid.R;
  grid.ncells = static_cast<std::size_t>(grid.dim[0] * grid.dim[1] * grid.dim[2]);
  grid.h = h;
  grid.inv_h = 1.0 / h;
  return grid;
}

// The finite points counting-sorted by cell: cell c holds sorted[begin[c] .. begin[c + 1]).
struct CellSortedPoints {
  std::vector<std::uint32_t> begin;     ///< ncells + 1 entries
  std::vector<std::uint32_t> cell;      ///< per input point (finite ones only): its cell
  std::vector<Eigen::Vector3f> sorted;  ///< the finite points in cell order
  std::vector<std::uint32_t> original;  ///< per sorted point: its input index
};
CellSortedPoints sort_by_cell(std::span<const Eigen::Vector3f> points, const CellGrid& grid, std::size_t finite) {
  const std::size_t n = points.size(), ncells = grid.ncells;
  CellSortedPoints out;
  out.begin.assign(ncells + 1, 0);
  out.cell.resize(n);
  std::vector<std::uint32_t>& begin = out.begin;
  for (std::size_t i = 0; i < n; ++i)
    if (points[i].allFinite()) ++begin[out.cell[i] = static_cast<std::uint32_t>(grid.cell_of(points[i], nullptr))];
  for (std::size_t c = 1; c < ncells; ++c) begin[c] += begin[c - 1];
  begin[ncells] = static_cast<std::uint32_t>(finite);
  out.sorted.resize(finite);
  out.original.resize(finite);
  for (std::size_t i = n; i-- > 0;)  // reverse scatter: stable within a cell
    if (points[i].allFinite()) {
      const std::uint32_t pos = --begin[out.cell[i]];
      out.sorted[pos] = points[i];
      out.original[pos] = static_cast<std::uint32_t>(i);
    }
  return out;
}

// The cube of cells within R, by lower bound; a cell outside the cube is ≥ R cells away, so a bound
// is capped at R² (stopping on it stays exact for the cells outside). Nearest first; within a bound,
// the centre cell, then faces, edges, corners: close candidates come early, the k-th distance drops
// fast and more cells are skipped by their tight bound.
std::vector<Offset> ring_offsets(const CellGrid& grid) {
  const int R = grid.R;
  std::vector<Offset> offsets;
  for (int dz = -R; dz <= R; ++dz)
    for (int dy = -R; dy <= R; ++dy)
      for (int dx = -R; dx <= R; ++dx) {
        auto m = [](int d) { return std::max(std::abs(d) - 1, 0); };
        const int g = m(dx) * m(dx) + m(dy) * m(dy) + m(dz) * m(dz);
        offsets.push_back({(std::int64_t(dz) * grid.dim[1] + dy) * grid.dim[0] + dx, dx, dy, dz, std::min(g, R * R)});
      }
  auto l2 = [](const Offset& a) { return a.dx * a.dx + a.dy * a.dy + a.dz * a.dz; };
  std::stable_sort(offsets.begin(), offsets.end(),
                   [&](const Offset& a, const Offset& b) { return a.g != b.g ? a.g < b.g : l2(a) < l2(b); });
  return offsets;
}

// The 3 × 3 × 3 block around a cell as linear offsets: centre, faces, edges, corners (near candidates
// first keep the insertions into the top-k few).
std::vector<std::int64_t> block_offsets(const CellGrid& grid) {
  const std::array<std::int64_t, 3>& dim = grid.dim;
  std::vector<std::int64_t> block;
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) block.push_back((std::int64_t(dz) * dim[1] + dy) * dim[0] + dx);
  std::stable_sort(block.begin(), block.end(), [&](std::int64_t a, std::int64_t b) {
    auto l1 = [&](std::int64_t o) {
      const std::int64_t z = (o + dim[0] * dim[1] + dim[0] + 1) / (dim[0] * dim[1]) - 1;
      const std::int64_t rest = o - z * dim[0] * dim[1];
      const std::int64_t y = (rest + dim[0] + 1) / dim[0] - 1;
      return std::abs(z) + std::abs(y) + std::abs(rest - y * dim[0]);
    };
    return l1(a) < l1(b);
  });
  return block;
}

// The queries of one slice (whole cells of the sorted order), with their own scratch state: slices write
// disjoint entries of `mean` and compute each exactly as a single thread would.
class SliceQueries {
 public:
  SliceQueries(const CellGrid& grid, const CellSortedPoints& cells, const std::vector<Offset>& offsets,
               const std::vector<std::int64_t>& block, int K, int max_shell, GridKnnStats& st, std::vector<float>& mean)
      : grid_(grid),
        cells_(cells),
        offsets_(offsets),
        block_(block),
        K_(K),
        max_shell_(std::max(grid.R, max_shell)),
        h2_(static_cast<float>(grid.h * grid.h * kSlack * kSlack)),
        st_(st),
        mean_(mean) {
    top_.k = K;
  }

  // Fast path, batched per cell: the points of the 3 × 3 × 3 cells around a cell are gathered once
  // (structure of arrays) and every query of that cell scans them in one vectorisable loop. The result
  // is exact when the k-th distance is within the query's distance to the outside of that block,
  // (1 + min(frac, 1 − frac)) cells; otherwise the query takes the general path, search().
  void run(std::uint32_t slice_begin, std::uint32_t slice_end) {
    for (std::uint32_t j0 = slice_begin; j0 < slice_end;) {
      const std::size_t c = cells_.cell[cells_.original[j0]];
      const std::uint32_t j1 = cells_.begin[c + 1];
      std::uint32_t self0 = 0;
      const std::size_t nb = gather_block(c, &self0);
      answer_cell(j0, j1, nb, self0);
      j0 = j1;
    }
  }

 private:
  // The block's points into bx, by, bz; returns their count, *self0 = the position of cell c's first.
  std::size_t gather_block(std::size_t c, std::uint32_t* self0) {
    const std::vector<std::uint32_t>& begin = cells_.begin;
    std::size_t nb = 0;
    for (const std::int64_t off : block_) {
      const std::size_t cc = static_cast<std::size_t>(static_cast<std::int64_t>(c) + off);
      nb += begin[cc + 1] - begin[cc];
    }
    if (bx_.size() < nb) bx_.resize(nb), by_.resize(nb), bz_.resize(nb), bd_.resize(nb), bc_.resize(nb);
    float* __restrict X = bx_.data();
    float* __restrict Y = by_.data();
    float* __restrict Z = bz_.data();
    std::uint32_t w = 0;
    for (const std::int64_t off : block_) {
      const std::size_t cc = static_cast<std::size_t>(static_cast<std::int64_t>(c) + off);
      if (off == 0) *self0 = w;
      for (std::uint32_t m = begin[cc], e = begin[cc + 1]; m < e; ++m, ++w) {
        X[w] = cells_.sorted[m].x();
        Y[w] = cells_.sorted[m].y();
        Z[w] = cells_.sorted[m].z();
      }
    }
    return nb;
  }

  // The queries j0 .. j1 of one cell against the nb gathered block points.
  void answer_cell(std::uint32_t j0, std::uint32_t j1, std::size_t nb, std::uint32_t self0) {
    const std::vector<Eigen::Vector3f>& sorted = cells_.sorted;
    const float* __restrict X = bx_.data();
    const float* __restrict Y = by_.data();
    const float* __restrict Z = bz_.data();
    float* __restrict D = bd_.data();
    float* __restrict Cn = bc_.data();
    const float h2 = h2_;
    float guess = guess_;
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
      grid_.cell_of(sorted[j], &frac);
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
      if (nc < static_cast<std::size_t>(K_) && t < inside) nc = compress(D, nb, t = inside, Cn);
      if (nc < static_cast<std::size_t>(K_)) {
        ++st_.general;
        search(j);
      } else {
        top_.select(Cn, nc);
      }
      guess = top_.worst() * kGuess;
      mean_[cells_.original[j]] = top_.mean_distance();
    }
    guess_ = guess;
  }

  // One query, the exact general path: cells nearest-bound first, then shells, then the KD-tree.
  void search(std::uint32_t j) {
    const Eigen::Vector3f& q = cells_.sorted[j];
    std::array<double, 3> frac{};
    const std::size_t c = grid_.cell_of(q, &frac);
    if (search_cube(j, c, frac)) return;
    const int r = search_shells(q, c);
    if (top_.worst() > static_cast<float>(r * r) * h2_) search_kdtree(j);
  }

  // The cube of cells within R, nearest bound first: fills top_; true when it settled the query.
  bool search_cube(std::uint32_t j, std::size_t c, const std::array<double, 3>& frac) {
    const int R = grid_.R;
    const Eigen::Vector3f& q = cells_.sorted[j];
    for (int a = 0; a < 3; ++a)
      for (int d = -R; d <= R; ++d) {
        const double g = d > 0 ? d - frac[a] : (d < 0 ? frac[a] - d - 1 : 0.0);
        gap2_[a][d + R] = static_cast<float>(g * g) * h2_;
      }
    top_.n = 0;
    for (const Offset& off : offsets_) {
      float worst = top_.worst();
      if (static_cast<float>(off.g) * h2_ >= worst) return true;
      if (gap2_[0][off.dx + R] + gap2_[1][off.dy + R] + gap2_[2][off.dz + R] >= worst) continue;
      const std::size_t cc = static_cast<std::size_t>(static_cast<std::int64_t>(c) + off.delta);
      for (std::uint32_t m = cells_.begin[cc], e = cells_.begin[cc + 1]; m < e; ++m) {
        if (m == j) continue;
        const float d2 = dist2(q, cells_.sorted[m]);
        if (d2 < worst) {
          top_.push(d2);
          worst = top_.worst();
        }
      }
    }
    return false;
  }

  // Beyond the cube (isolated points): whole shells of cells at Chebyshev distance r > R, clipped to the
  // grid, up to max_shell; after shell r every unvisited cell is ≥ r cells away. Returns the last r.
  int search_shells(const Eigen::Vector3f& q, std::size_t c) {
    const int R = grid_.R;
    const std::array<std::int64_t, 3>& dim = grid_.dim;
    int r = R;
    if (top_.worst() > static_cast<float>(r * r) * h2_) ++st_.shells;
    while (top_.worst() > static_cast<float>(r * r) * h2_ && r < max_shell_) {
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
            for (std::uint32_t m = cells_.begin[cell_id], e = cells_.begin[cell_id + 1]; m < e; ++m) {
              const float d2 = dist2(q, cells_.sorted[m]);
              if (d2 < top_.worst()) top_.push(d2);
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
    return r;
  }

  // Still not settled within max_shell cells: exact KD-tree query (built on first use), k + 1 including
  // the point itself.
  void search_kdtree(std::uint32_t j) {
    ++st_.fallback;
    if (!tree_) {
      adaptor_.emplace(PointSpanAdaptor{cells_.sorted});
      tree_ = std::make_unique<PointKdTree>(3, *adaptor_, nanoflann::KDTreeSingleIndexAdaptorParams(16));
      tree_->buildIndex();
    }
    std::array<std::uint32_t, kMaxNeighbours + 1> idx;
    std::array<float, kMaxNeighbours + 1> d2;
    nanoflann::KNNResultSet<float, std::uint32_t> rs(K_ + 1);
    rs.init(idx.data(), d2.data());
    tree_->findNeighbors(rs, cells_.sorted[j].data(), nanoflann::SearchParams(32, 0, false));
    int taken = 0;
    for (std::size_t i = 0; i < rs.size() && taken < K_; ++i)
      if (idx[i] != j) top_.d2[taken++] = d2[i];
    top_.n = taken;
  }

  const CellGrid& grid_;
  const CellSortedPoints& cells_;
  const std::vector<Offset>& offsets_;
  const std::vector<std::int64_t>& block_;
  const int K_, max_shell_;
  const float h2_;  ///< squared cell edge, shrunk by kSlack²: lower bounds in cells² × h2_ stay exact
  GridKnnStats& st_;
  std::vector<float>& mean_;
  TopK top_;
  std::array<std::array<float, 33>, 3> gap2_{};  ///< per axis, per offset d + R: squared distance to that cell slab
  std::vector<float> bx_, by_, bz_, bd_, bc_;    ///< the gathered block (SoA), its distances, the candidates
  float guess_ = kInf;                           ///< the previous query's k-th distance × kGuess
  std::optional<PointSpanAdaptor> adaptor_;      ///< the KD-tree fallback, built lazily
  std::unique_ptr<PointKdTree> tree_;
};

// Slices of about equal query counts, cut at cell boundaries: T + 1 bounds into the sorted order.
std::vector<std::uint32_t> slice_cuts(const CellSortedPoints& cells, std::size_t finite, int T) {
  std::vector<std::uint32_t> cut(T + 1, static_cast<std::uint32_t>(finite));
  cut[0] = 0;
  for (int t = 1; t < T; ++t) {
    std::uint32_t j = std::max(cut[t - 1], static_cast<std::uint32_t>(finite * t / T));
    while (j > 0 && j < finite && cells.cell[cells.original[j]] == cells.cell[cells.original[j - 1]]) ++j;
    cut[t] = j;
  }
  return cut;
}

}  // namespace

std::vector<float> knn_mean_distances(std::span<const Eigen::Vector3f> points, int neighbours, const GridKnnOptions& o,
                                      GridKnnStats* out_stats) {
  GridKnnStats st;
  const std::size_t n = points.size();
  std::vector<float> mean(n, kInf);
  const FiniteBox box = finite_box(points, st);
  const std::size_t finite = box.finite;
  const int K =
      static_cast<int>(std::min<std::size_t>(std::clamp(neighbours, 0, kMaxNeighbours), finite ? finite - 1 : 0));
  if (K == 0) {
    for (std::size_t i = 0; i < n; ++i)
      if (points[i].allFinite()) mean[i] = 0;
    if (out_stats) *out_stats = st;
    return mean;
  }
  const CellGrid grid = make_grid(box, o);
  st.cell = grid.h;
  st.cells = grid.ncells;
  const CellSortedPoints cells = sort_by_cell(points, grid, finite);
  const std::vector<Offset> offsets = ring_offsets(grid);
  const std::vector<std::int64_t> block = block_offsets(grid);
  const int T = thread_count(o.threads, finite, 2048);
  const std::vector<std::uint32_t> cut = slice_cuts(cells, finite, T);
  std::vector<GridKnnStats> slice_stats(T);
  run_slices(T, [&](int t) {
    SliceQueries(grid, cells, offsets, block, K, o.max_shell, slice_stats[t], mean).run(cut[t], cut[t + 1]);
  });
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
