#include "backend/map/integrate.hpp"

#include <algorithm>
#include <bit>
#include <utility>
#include <cmath>
#include <iterator>
#include <stdexcept>

#include "backend/map/class_fusion.hpp"
#include "backend/map/float_vectors.hpp"

namespace edgescene::map {

namespace {

// Rescale a per-voxel product of likelihoods every few points so that it cannot underflow: each factor
// is ≥ e^floor (1e-4), and 8 such factors stay above the smallest normal float.
constexpr int kRescaleEvery = 8;
// The dense numbering grid's limit: 4 M cells (16 MB); larger voxel boxes are sorted instead.
constexpr std::int64_t kMaxGridCells = std::int64_t{1} << 22;

// Sorts the valid points by voxel, stably (cloud order within a voxel): on return the low 32 bits of
// items[k] are the k-th point number in voxel order, and the high 32 bits are equal exactly when two
// points share a voxel. The frame's voxel box [lo, hi] is packed into a
// relative key of ≤ 32 bits (a 12 m frame at 10 cm needs 24) and LSD-radix-sorted ≤ 12 bits per pass; a box
// too large for that falls back to std::stable_sort on the full keys.
void sort_by_voxel(const VoxelIndex* idx, std::size_t n, const VoxelIndex& lo, const VoxelIndex& hi,
                   std::vector<std::uint64_t>& items, std::vector<std::uint64_t>& tmp,
                   std::vector<std::pair<VoxelKey, std::uint32_t>>& wide, std::vector<std::uint32_t>& hist) {
  items.resize(n);
  if (n == 0) return;
  int bits[3];
  for (int a = 0; a < 3; ++a) bits[a] = std::bit_width(static_cast<std::uint32_t>(hi[a] - lo[a]));
  const int total = bits[0] + bits[1] + bits[2];
  if (total > 32) {
    wide.resize(n);
    for (std::size_t i = 0; i < n; ++i) wide[i] = {pack_key(idx[i]), static_cast<std::uint32_t>(i)};
    std::stable_sort(wide.begin(), wide.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    std::uint64_t run = 0;
    for (std::size_t i = 0; i < n; ++i) {
      run += i > 0 && wide[i].first != wide[i - 1].first;
      items[i] = run << 32 | wide[i].second;
    }
    return;
  }
  // Digits of up to 12 bits (a 4096-entry histogram stays in L1): a 12 m frame at 10 cm sorts in 2 passes.
  const int passes = (total + 11) / 12, digit = passes > 0 ? (total + passes - 1) / passes : 1;
  const std::uint64_t mask = (1ull << digit) - 1;
  hist.assign(static_cast<std::size_t>(passes) << digit, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint64_t rel = static_cast<std::uint64_t>(idx[i].x() - lo.x()) |
                              (static_cast<std::uint64_t>(idx[i].y() - lo.y()) << bits[0]) |
                              (static_cast<std::uint64_t>(idx[i].z() - lo.z()) << (bits[0] + bits[1]));
    items[i] = rel << 32 | i;
    for (int p = 0; p < passes; ++p) ++hist[(static_cast<std::size_t>(p) << digit) + ((rel >> (digit * p)) & mask)];
  }
  tmp.resize(n);
  for (int p = 0; p < passes; ++p) {
    std::uint32_t* h = hist.data() + (static_cast<std::size_t>(p) << digit);
    std::uint32_t off = 0;
    for (std::uint64_t b = 0; b <= mask; ++b) off += std::exchange(h[b], off);
    const int shift = 32 + digit * p;
    for (std::size_t i = 0; i < n; ++i) tmp[h[(items[i] >> shift) & mask]++] = items[i];
    items.swap(tmp);
  }
}

// The voxel of a world point w (float, as transformed from the sensor frame); false when its index
// would leave the key range. kChecked = false skips those tests, for a caller that knows every point is
// far inside the range. integrate() and unique_endpoints() share it, so that points on voxel faces
// (walls of a synthetic room) land in the same voxel in both.
template <bool kChecked>
[[gnu::always_inline]] inline bool world_voxel(const Eigen::Vector3f& w, double inv_res, VoxelIndex* v) {
  const double wx = w.x() * inv_res, wy = w.y() * inv_res, wz = w.z() * inv_res;
  if (kChecked && !(std::abs(wx) < 2e9 && std::abs(wy) < 2e9 && std::abs(wz) < 2e9))
    return false;  // far beyond any key
  const std::int64_t fx = floor_to_int(wx), fy = floor_to_int(wy), fz = floor_to_int(wz);
  if (kChecked && !index_in_range(fx, fy, fz)) return false;
  *v = VoxelIndex(static_cast<std::int32_t>(fx), static_cast<std::int32_t>(fy), static_cast<std::int32_t>(fz));
  return true;
}

// Grows a per-frame scratch array, never shrinks it: a vector trimmed and grown back value-initialises
// the regrown part on every frame (the point records: 0.46 MB on the bench frame; not measurable on its
// own there). Only the first `n` elements are meaningful after a call.
template <class T>
void grow(std::vector<T>& v, std::size_t n) {
  if (v.size() < n) v.resize(n);
}

// What one probability row did to its voxel's product.
enum class RowFold { kPerson, kFused, kUniform };

// One row of kFusedClasses likelihoods into the voxel's product `a`: the row clamped to [0, 1e30]
// (NaN and negatives count as 0), its sum and maximum, the person rule, then the floored normalised
// likelihoods into the product, rescaled every kRescaleEvery rows so that it cannot underflow.
[[gnu::always_inline]] inline RowFold fold_row_fused(const float* prob, int person, float floor_p, float* a,
                                                     int& since_rescale) {
  using simd::V4;
  const V4 zero = simd::splat4(0.f), big = simd::splat4(1e30f);
  V4 q[4];
  for (int k = 0; k < 4; ++k) q[k] = simd::min4(simd::max4(simd::load4(prob + 4 * k), zero), big);
  const float sum = simd::hsum4((q[0] + q[1]) + (q[2] + q[3]));
  const float best = simd::hmax4(simd::max4(simd::max4(q[0], q[1]), simd::max4(q[2], q[3])));
  if (person >= 0 && prob[person] > 0.f && prob[person] >= best) return RowFold::kPerson;
  if (!(sum > 1e-30f && sum < 1e30f)) return RowFold::kUniform;
  const V4 inv = simd::splat4(1.f / sum), fl = simd::splat4(floor_p);
  for (int k = 0; k < 4; ++k) simd::store4(a + 4 * k, simd::load4(a + 4 * k) * simd::max4(q[k] * inv, fl));
  if (++since_rescale == kRescaleEvery) {
    V4 v[4];
    for (int k = 0; k < 4; ++k) v[k] = simd::load4(a + 4 * k);
    const V4 inv_m = simd::splat4(1.f / simd::hmax4(simd::max4(simd::max4(v[0], v[1]), simd::max4(v[2], v[3]))));
    for (int k = 0; k < 4; ++k) simd::store4(a + 4 * k, v[k] * inv_m);
    since_rescale = 0;
  }
  return RowFold::kFused;
}

// The same for any class count C.
[[gnu::always_inline]] inline RowFold fold_row(const float* prob, int C, int person, float floor_p, float* a,
                                               int& since_rescale) {
  float sum = 0, best = 0;
#pragma omp simd reduction(+ : sum) reduction(max : best)
  for (int c = 0; c < C; ++c) {
    const float q = prob[c] > 0.f ? (prob[c] < 1e30f ? prob[c] : 1e30f) : 0.f;
    sum += q;
    best = q > best ? q : best;
  }
  if (person >= 0 && prob[person] > 0.f && prob[person] >= best) return RowFold::kPerson;
  if (!(sum > 1e-30f && sum < 1e30f)) return RowFold::kUniform;
  const float inv = 1.f / sum;
  for (int c = 0; c < C; ++c) {
    const float q = (prob[c] > 0.f ? (prob[c] < 1e30f ? prob[c] : 1e30f) : 0.f) * inv;
    a[c] *= q > floor_p ? q : floor_p;
  }
  if (++since_rescale == kRescaleEvery) {
    float m = 0.f;
#pragma omp simd reduction(max : m)
    for (int c = 0; c < C; ++c) m = a[c] > m ? a[c] : m;
    const float inv_m = 1.f / m;
    for (int c = 0; c < C; ++c) a[c] *= inv_m;
    since_rescale = 0;
  }
  return RowFold::kFused;
}

}  // namespace

IntegrationStats Integrator::integrate(VoxelMap& map, const SemanticCloud& cloud,
                                       const Eigen::Isometry3d& T_world_sensor) {
  const int C = map.num_classes();
  if (cloud.num_classes != C || !cloud.consistent())
    throw std::invalid_argument("integrate: cloud has " + std::to_string(cloud.num_classes) +
                                " classes (or a probability block of the wrong size), the map " + std::to_string(C));
  // The default taxonomy gets fully unrolled per-class loops; any other class count the generic ones.
  static_assert(semantic::kNumClasses == kFusedClasses, "the default taxonomy has the fixed-size fusion kernel");
  return C == semantic::kNumClasses ? run<semantic::kNumClasses>(map, cloud, T_world_sensor)
                                    : run<0>(map, cloud, T_world_sensor);
}

template <int N>
IntegrationStats Integrator::run(VoxelMap& map, const SemanticCloud& cloud, const Eigen::Isometry3d& T_world_sensor) {
  IntegrationStats st;
  st.points_in = cloud.size();
  const std::uint32_t frame = map.next_frame();
  endpoints_.clear();
  to_erase_.clear();
  VoxelBox box;
  const std::size_t n_valid = collect_points(map, cloud, T_world_sensor, st, box);
  number_voxels(n_valid, box);
  accumulate_points<N>(map, cloud, n_valid, st);
  store_voxels<N>(map, frame, st);
  st.endpoints = endpoints_.size();
  if (options_.ray_cast && !endpoints_.empty()) free_space(map, T_world_sensor, frame, st);
  return st;
}

// 1. Per point: range checks and voxel. (The probability rows are read once, in accumulate_points.)
//    A non-finite coordinate makes r² NaN or ∞, which fails the range test: the finite test runs only
//    for the points that failed it. When every point in range lands well inside the key range (the
//    sensor within ±50 km of the origin), the key range tests are skipped as well.
std::size_t Integrator::collect_points(const VoxelMap& map, const SemanticCloud& cloud,
                                       const Eigen::Isometry3d& T_world_sensor, IntegrationStats& st, VoxelBox& box) {
  const Eigen::Matrix3f R = T_world_sensor.rotation().cast<float>();
  const Eigen::Vector3f t = T_world_sensor.translation().cast<float>();
  const double inv_res = 1.0 / map.resolution();
  const float min2 = static_cast<float>(options_.min_range * options_.min_range);
  const float max2 = static_cast<float>(options_.max_range * options_.max_range);
  // Written by index (no per-point capacity checks); the first n_valid entries are this frame's.
  grow(idx_, cloud.size());
  grow(pts_, cloud.size());
  std::size_t n_valid = 0, out_of_range = 0, nonfinite = 0;  // counted here, in registers
  box.lo = VoxelIndex::Constant(kIndexMax);
  box.hi = VoxelIndex::Constant(kIndexMin);
  const double key_reach = 0.5 * kIndexMax * map.resolution();  // half the key range, in m
  const bool keys_safe = std::sqrt(max2) + t.cast<double>().norm() < key_reach;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3f& p = cloud.points[i];
    const float r2 = p.squaredNorm();
    if (!(r2 >= min2 && r2 <= max2)) {
      ++(p.allFinite() ? out_of_range : nonfinite);
      continue;
    }
    const Eigen::Vector3f w = R * p + t;
    VoxelIndex v;
    if (!(keys_safe ? world_voxel<false>(w, inv_res, &v) : world_voxel<true>(w, inv_res, &v))) {
      ++out_of_range;
      continue;
    }
    box.lo = box.lo.cwiseMin(v);
    box.hi = box.hi.cwiseMax(v);
    idx_[n_valid] = v;
    pts_[n_valid++] = {w.x(), w.y(), w.z(), static_cast<std::uint32_t>(i)};
  }
  st.out_of_range += out_of_range;
  st.nonfinite += nonfinite;
  return n_valid;
}

// 2a. Bin by voxel without per-point hashing: number the voxels in order of first appearance through a
//     dense grid over the frame's voxel box when it is small enough (a 12 × 12 × 6 m box at 10 cm is
//     0.9 M cells, 3.5 MB; only the cells used are reset), else in key order by a stable sort. Fills
//     rank_ (per valid point: its voxel's number) and first_ (per voxel: its first valid point).
void Integrator::number_voxels(std::size_t n_valid, const VoxelBox& box) {
  const VoxelIndex& lo = box.lo;
  const VoxelIndex& hi = box.hi;
  grow(rank_, n_valid);
  first_.clear();
  const std::int64_t nx = std::int64_t{hi.x()} - lo.x() + 1, ny = std::int64_t{hi.y()} - lo.y() + 1,
                     nz = std::int64_t{hi.z()} - lo.z() + 1;
  if (n_valid > 0 && nx * ny * nz <= kMaxGridCells) {
    if (grid_.size() < static_cast<std::size_t>(nx * ny * nz)) grid_.resize(static_cast<std::size_t>(nx * ny * nz), 0);
    const auto cell = [&](const VoxelIndex& v) {
      return static_cast<std::size_t>((v.x() - lo.x()) + nx * ((v.y() - lo.y()) + ny * (v.z() - lo.z())));
    };
    for (std::size_t j = 0; j < n_valid; ++j) {
      std::uint32_t& g = grid_[cell(idx_[j])];
      if (g == 0) {
        first_.push_back(static_cast<std::uint32_t>(j));
        g = static_cast<std::uint32_t>(first_.size());
      }
      rank_[j] = g - 1;
    }
    for (const std::uint32_t j : first_) grid_[cell(idx_[j])] = 0;
  } else {
    sort_by_voxel(idx_.data(), n_valid, lo, hi, items_, items_tmp_, wide_, hist_);
    for (std::size_t k = 0; k < n_valid; ++k) {
      const std::uint32_t j = static_cast<std::uint32_t>(items_[k]);
      if (k == 0 || (items_[k] >> 32) != (items_[k - 1] >> 32)) first_.push_back(j);
      rank_[j] = static_cast<std::uint32_t>(first_.size() - 1);
    }
  }
}

// 2b. The points in cloud order (the probability rows, most of the frame's bytes, stream from memory)
//     into per-voxel accumulators, which stay in cache: the product of the floored likelihoods (Bayes'
//     rule: the normaliser is a constant, applied once by the fusion) and the point statistics. Within
//     a voxel the products are taken in cloud order. Person points only mark their voxel as an endpoint.
template <int N>
void Integrator::accumulate_points(const VoxelMap& map, const SemanticCloud& cloud, std::size_t n_valid,
                                   IntegrationStats& st) {
  const int C = N > 0 ? N : map.num_classes();
  const float floor_p = std::exp(map.options().log_prob_floor);
  const double res = map.resolution();
  const int person = options_.person_class < C ? options_.person_class : -1;
  const std::size_t n_vox = first_.size();
  acc_.assign(n_vox * C, 1.f);
  geo_.assign(n_vox, VoxelSums{});
  for (std::size_t r = 0; r < n_vox; ++r) geo_[r].corner = (idx_[first_[r]].cast<double>() * res).cast<float>();
  for (std::size_t j = 0; j < n_valid; ++j) {
    if (j + 8 < n_valid) __builtin_prefetch(acc_.data() + std::size_t{rank_[j + 8]} * C);
    const ValidPoint& vp = pts_[j];
    const float* prob = cloud.probs.data() + std::size_t{vp.row} * C;
    const std::uint32_t r = rank_[j];
    VoxelSums& g = geo_[r];
    float* a = acc_.data() + std::size_t{r} * C;
    RowFold fold;
    if constexpr (N == kFusedClasses)
      fold = fold_row_fused(prob, person, floor_p, a, g.since_rescale);
    else
      fold = fold_row(prob, C, person, floor_p, a, g.since_rescale);
    if (fold == RowFold::kPerson) {
      ++st.person_points;
      continue;
    }
    if (fold == RowFold::kUniform) ++st.bad_probs;  // uniform likelihood: geometry only
    const Eigen::Vector3f q = Eigen::Vector3f(vp.x, vp.y, vp.z) - g.corner;
    g.s[0] += 1.f, g.s[1] += q.x(), g.s[2] += q.y(), g.s[3] += q.z();
    g.s[4] += q.x() * q.x(), g.s[5] += q.x() * q.y(), g.s[6] += q.x() * q.z(), g.s[7] += q.y() * q.y(),
        g.s[8] += q.y() * q.z(), g.s[9] += q.z() * q.z();
  }
}

// 2c. Per voxel of the frame: a ray endpoint; unless it had person points only, one Bayesian update, one
//     occupancy hit and one merge of its point statistics into the stored voxel.
template <int N>
void Integrator::store_voxels(VoxelMap& map, std::uint32_t frame, IntegrationStats& st) {
  const int C = N > 0 ? N : map.num_classes();
  const std::size_t n_vox = first_.size();
  float ll[1024];
  fused_slots_.clear();
  if (n_vox > 0) map.prefetch_key(pack_key(idx_[first_[0]]));
  for (std::size_t r = 0; r < n_vox; ++r) {
    const VoxelIndex v = idx_[first_[r]];
    if (r + 1 < n_vox) map.prefetch_key(pack_key(idx_[first_[r + 1]]));  // the next voxel's hash slot
    endpoints_.push_back(v);
    const VoxelSums& g = geo_[r];
    if (g.s[0] == 0.f) continue;  // person points only: a ray endpoint, never stored
    const float* a = acc_.data() + r * C;
    bool inserted = false;
    const VoxelMap::Slot s = map.find_or_insert_key(pack_key(v), &inserted);
    st.new_voxels += inserted;
    st.points_fused += static_cast<std::size_t>(g.s[0]);
    map.state(s).stamp = frame;  // endpoint of this frame: its rays never free it
    if constexpr (N == kFusedClasses) {
      // Fused in one batch below; the products move down to the front of acc_ (r ≥ the batch count).
      if (fused_slots_.size() != r) std::copy(a, a + N, acc_.data() + fused_slots_.size() * N);
      fused_slots_.push_back(s);
    } else {
      for (int c = 0; c < C; ++c) ll[c] = fast_log(std::max(a[c], kTiny));
      map.fuse(s, std::span<const float>(ll, C));
    }
    map.hit(s);
    const float n = g.s[0], inv_n = 1.f / n;
    const Eigen::Vector3f mean(g.s[1] * inv_n, g.s[2] * inv_n, g.s[3] * inv_n);
    const float scatter[6] = {g.s[4] - n * mean.x() * mean.x(), g.s[5] - n * mean.x() * mean.y(),
                              g.s[6] - n * mean.x() * mean.z(), g.s[7] - n * mean.y() * mean.y(),
                              g.s[8] - n * mean.y() * mean.z(), g.s[9] - n * mean.z() * mean.z()};
    map.merge_points(s, static_cast<int>(n), g.corner + mean, scatter);
  }
  if constexpr (N == kFusedClasses) map.fuse_products(fused_slots_.data(), acc_.data(), fused_slots_.size());
}

IntegrationStats integrate(VoxelMap& map, const SemanticCloud& cloud, const Eigen::Isometry3d& T_world_sensor,
                           const IntegrateOptions& options) {
  Integrator integrator(options);
  return integrator.integrate(map, cloud, T_world_sensor);
}

std::vector<VoxelIndex> unique_endpoints(const SemanticCloud& cloud, const Eigen::Isometry3d& T_world_sensor,
                                         double resolution, const IntegrateOptions& options) {
  // Exactly integrate()'s arithmetic (float transform, same rounding), so that the floor casts the
  // very same rays: points on voxel faces (walls of a synthetic room) must land in the same voxel.
  const Eigen::Matrix3f R = T_world_sensor.rotation().cast<float>();
  const Eigen::Vector3f t = T_world_sensor.translation().cast<float>();
  const double inv_res = 1.0 / resolution;
  const float min2 = static_cast<float>(options.min_range * options.min_range);
  const float max2 = static_cast<float>(options.max_range * options.max_range);
  std::vector<VoxelKey> keys;
  keys.reserve(cloud.size());
  for (const Eigen::Vector3f& p : cloud.points) {
    const float r2 = p.squaredNorm();  // NaN or ∞ for a non-finite point: out of range
    if (!(r2 >= min2 && r2 <= max2)) continue;
    VoxelIndex v;
    if (world_voxel<true>(R * p + t, inv_res, &v)) keys.push_back(pack_key(v));
  }
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  std::vector<VoxelIndex> out;
  out.reserve(keys.size());
  for (VoxelKey k : keys) out.push_back(unpack_key(k));
  return out;
}

FreeSpaceComparison compare_free_space(const VoxelMap& map, const Eigen::Vector3d& origin_world,
                                       const std::vector<VoxelIndex>& endpoints, const FreeSpaceOptions& options) {
  const Eigen::Vector3d origin = origin_world / map.resolution();
  auto walk = [&](const FreeSpaceOptions& o) {
    std::vector<VoxelKey> keys;
    WalkedSet walked;
    cast_free_space<OccupancyFilter::kBlockShift>(
        origin, endpoints, o, walked, [](const VoxelIndex&) {},
        [&](std::int32_t bx, std::int32_t by, std::int32_t bz) { return map.filter().block_empty(bx, by, bz); },
        [&](std::int32_t x, std::int32_t y, std::int32_t z) {
          keys.push_back(pack_key(x, y, z));
          return true;
        });
    std::sort(keys.begin(), keys.end());
    keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
    return keys;
  };
  FreeSpaceOptions exact = options;
  exact.shared_prefixes = false;
  const std::vector<VoxelKey> a = walk(exact), b = walk(options);
  std::vector<VoxelKey> missed, extra;
  std::set_difference(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(missed));
  std::set_difference(b.begin(), b.end(), a.begin(), a.end(), std::back_inserter(extra));
  FreeSpaceComparison c{a.size(), b.size(), missed.size(), extra.size(), 0};
  for (VoxelKey k : missed) c.missed_stored += map.find_key(k) != VoxelMap::kNoSlot;
  return c;
}

}  // namespace edgescene::map
