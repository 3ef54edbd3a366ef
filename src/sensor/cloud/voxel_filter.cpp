#include "sensor/cloud/voxel_filter.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <type_traits>

#include "sensor/cloud/parallel.hpp"

namespace edgescene::sensor::cloud {
namespace {

struct Accum {
  double x = 0, y = 0, z = 0;
  std::uint32_t n = 0;
};

// Open addressing with linear probing; key 0 is never produced (offset keeps every field ≥ 1).
template <class Key>
class KeyTable {
 public:
  explicit KeyTable(std::size_t expected) { resize(std::bit_ceil(std::max<std::size_t>(1024, expected * 2))); }
  std::uint32_t find_or_insert(Key key, std::uint32_t next_index) {
    if ((size_ + 1) * 2 > keys_.size()) grow();
    std::size_t h = hash(key);
    while (true) {
      if (keys_[h] == key) return vals_[h];
      if (keys_[h] == 0) {
        keys_[h] = key;
        vals_[h] = next_index;
        ++size_;
        return next_index;
      }
      h = (h + 1) & mask_;
    }
  }

 private:
  // Fibonacci hashing: the product's top bits depend on every key bit (the low bits would ignore x).
  std::size_t hash(Key k) const { return static_cast<std::size_t>((std::uint64_t(k) * 0x9E3779B97F4A7C15ull) >> shift_); }
  void resize(std::size_t cap) {
    keys_.assign(cap, 0);
    vals_.assign(cap, 0);
    mask_ = cap - 1;
    shift_ = 64 - std::countr_zero(cap);
    size_ = 0;
  }
  void grow() {
    std::vector<Key> k = std::move(keys_);
    std::vector<std::uint32_t> v = std::move(vals_);
    resize(k.size() * 2);
    for (std::size_t i = 0; i < k.size(); ++i)
      if (k[i]) {
        std::size_t h = hash(k[i]);
        while (keys_[h]) h = (h + 1) & mask_;
        keys_[h] = k[i];
        vals_[h] = v[i];
        ++size_;
      }
  }
  std::vector<Key> keys_;
  std::vector<std::uint32_t> vals_;
  std::size_t mask_ = 0, size_ = 0;
  int shift_ = 64;
};

// floor(x) for |x| < 2^31 without a libm call (std::floor is one on baseline x86-64): truncate, then
// step down for negative non-integers. Bit-identical to std::floor on that range.
inline std::int32_t floor_int(float x) {
  const auto t = static_cast<std::int32_t>(x);
  return t - static_cast<std::int32_t>(x < static_cast<float>(t));
}

// Keys of a chunk of n ≤ kChunk points, 0 for points outside the cube (or NaN): fields
// floor(c · inv) + off of `bits` bits each. Coordinates are first split into arrays and the key loop is
// branch-free, so that both vectorise (4 wide on baseline x86-64 for 32-bit keys; 0.83 → 0.49 ms per
// 407 k points measured against the loop over the points themselves). Same float product and floor.
constexpr std::size_t kChunk = 1024;
template <class Key>
void chunk_keys(const Eigen::Vector3f* p, std::size_t n, float inv, float ext, std::int32_t off, int bits, Key* out) {
  std::array<float, kChunk> xs, ys, zs;
  for (std::size_t i = 0; i < n; ++i) xs[i] = p[i].x(), ys[i] = p[i].y(), zs[i] = p[i].z();
  using Wide = std::conditional_t<sizeof(Key) == 8, std::int64_t, std::int32_t>;  // no overflow in the sum
  for (std::size_t i = 0; i < n; ++i) {
    const float x = xs[i], y = ys[i], z = zs[i];
    const bool in = (std::abs(x) < ext) & (std::abs(y) < ext) & (std::abs(z) < ext);
    const Key kx = static_cast<Key>(Wide(floor_int(x * inv)) + off), ky = static_cast<Key>(Wide(floor_int(y * inv)) + off);
    const Key kz = static_cast<Key>(Wide(floor_int(z * inv)) + off);
    out[i] = in ? static_cast<Key>((kx << (2 * bits)) | (ky << bits) | kz) : Key(0);
  }
}

template <class Key>
std::vector<Eigen::Vector3f> voxel_filter_with(std::span<const Eigen::Vector3f> points, float inv, float ext,
                                               std::int32_t off, int bits) {
  std::vector<Accum> acc;
  acc.reserve(points.size() / 8 + 16);
  KeyTable<Key> table(points.size() / 8);
  Key last_key = 0;
  std::uint32_t last = 0;
  // The current voxel's sums live in registers while consecutive points share it (written back on a
  // change): the same additions in the same order as summing into acc[last], without a store-to-load
  // dependency through memory per point. Keys are computed a chunk at a time (L1-sized buffer).
  Accum cur;
  std::array<Key, kChunk> keys;
  for (std::size_t c0 = 0; c0 < points.size(); c0 += kChunk) {
    const std::size_t m = std::min(kChunk, points.size() - c0);
    const Eigen::Vector3f* p = points.data() + c0;
    chunk_keys(p, m, inv, ext, off, bits, keys.data());
    for (std::size_t i = 0; i < m; ++i) {
      const Key key = keys[i];
      if (key == 0) continue;  // outside the cube or NaN
      if (key != last_key) {
        if (last_key != 0) acc[last] = cur;
        last = table.find_or_insert(key, static_cast<std::uint32_t>(acc.size()));
        if (last == acc.size()) acc.emplace_back();
        cur = acc[last];
        last_key = key;
      }
      cur.x += p[i].x();
      cur.y += p[i].y();
      cur.z += p[i].z();
      ++cur.n;
    }
  }
  if (last_key != 0) acc[last] = cur;
  std::vector<Eigen::Vector3f> out;
  out.reserve(acc.size());
  for (const Accum& a : acc)
    out.emplace_back(static_cast<float>(a.x / a.n), static_cast<float>(a.y / a.n), static_cast<float>(a.z / a.n));
  return out;
}

// Several threads, 32-bit keys: keys of all points first (slices), then every thread takes the voxels
// of one range of x cells (ranges of about equal point counts; runs along an image row stay in one
// range, so the ownership test predicts well) and sums their points in point order: each voxel is
// summed by one thread in the single-threaded order. The threads' voxel lists, each in first-seen
// order, are merged by first point index: the single-threaded output, bit for bit.
std::vector<Eigen::Vector3f> voxel_filter_threaded(std::span<const Eigen::Vector3f> points, float inv, float ext,
                                                   std::int32_t off, int bits, int threads) {
  const std::size_t n = points.size();
  std::vector<std::uint32_t> keys(n);
  const std::size_t chunks = (n + kChunk - 1) / kChunk;
  const std::size_t cells_x = std::size_t(1) << bits;
  std::vector<std::vector<std::uint32_t>> hist(threads, std::vector<std::uint32_t>(cells_x, 0));
  run_slices(threads, [&](int t) {
    for (std::size_t c = chunks * t / threads; c < chunks * (t + 1) / threads; ++c) {
      const std::size_t c0 = c * kChunk, m = std::min(kChunk, n - c0);
      chunk_keys(points.data() + c0, m, inv, ext, off, bits, keys.data() + c0);
      for (std::size_t i = c0; i < c0 + m; ++i) ++hist[t][keys[i] >> (2 * bits)];
    }
  });
  // x-cell ranges [cut[t], cut[t + 1]) of about equal point counts (key 0 = dropped points: x cell 0, unowned).
  std::vector<std::uint32_t> cut(threads + 1, static_cast<std::uint32_t>(cells_x));
  std::size_t total = 0;
  for (std::size_t x = 1; x < cells_x; ++x)
    for (int t = 0; t < threads; ++t) total += hist[t][x];
  cut[0] = 1;
  std::size_t seen = 0;
  for (std::size_t x = 1, t = 1; x < cells_x && t < static_cast<std::size_t>(threads); ++x) {
    for (int h = 0; h < threads; ++h) seen += hist[h][x];
    while (t < static_cast<std::size_t>(threads) && seen * threads >= total * t) cut[t++] = static_cast<std::uint32_t>(x + 1);
  }
  std::vector<std::vector<Accum>> acc(threads);
  std::vector<std::vector<std::uint32_t>> first(threads);
  run_slices(threads, [&](int t) {
    KeyTable<std::uint32_t> table(n / 8 / threads);
    std::vector<Accum>& a = acc[t];
    const std::uint32_t lo = cut[t], hi = cut[t + 1];
    std::uint32_t last_key = 0, last = 0;
    Accum cur;
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint32_t key = keys[i], x = key >> (2 * bits);
      if (x < lo || x >= hi) continue;  // another thread's voxel, or dropped (key 0)
      if (key != last_key) {
        if (last_key != 0) a[last] = cur;
        last = table.find_or_insert(key, static_cast<std::uint32_t>(a.size()));
        if (last == a.size()) a.emplace_back(), first[t].push_back(static_cast<std::uint32_t>(i));
        cur = a[last];
        last_key = key;
      }
      cur.x += points[i].x();
      cur.y += points[i].y();
      cur.z += points[i].z();
      ++cur.n;
    }
    if (last_key != 0) a[last] = cur;
  });
  std::size_t voxels = 0;
  for (const auto& a : acc) voxels += a.size();
  std::vector<Eigen::Vector3f> out;
  out.reserve(voxels);
  std::vector<std::size_t> next(threads, 0);
  for (std::size_t k = 0; k < voxels; ++k) {
    int best = -1;
    for (int t = 0; t < threads; ++t)
      if (next[t] < first[t].size() && (best < 0 || first[t][next[t]] < first[best][next[best]])) best = t;
    const Accum& v = acc[best][next[best]++];
    out.emplace_back(static_cast<float>(v.x / v.n), static_cast<float>(v.y / v.n), static_cast<float>(v.z / v.n));
  }
  return out;
}

}  // namespace

std::vector<Eigen::Vector3f> voxel_filter(std::span<const Eigen::Vector3f> points, const VoxelFilterOptions& o) {
  const float inv = static_cast<float>(1.0 / o.voxel);
  const float ext = static_cast<float>(o.half_extent);
  // 32-bit keys when three fields fit (the default ±10 m at 5 cm: 9 bits each), else 21-bit fields in
  // 64 bits (cells in [−2^20, 2^20)). Inside the cube floor(c · inv) lies in [−e − 1, e], e = ext · inv.
  const double e = std::ceil(static_cast<double>(ext) * static_cast<double>(inv)) + 2;
  const int bits = std::bit_width(static_cast<std::uint64_t>(2 * e + 2));
  if (3 * bits <= 32) {
    const int threads = thread_count(o.threads, points.size(), std::size_t(1) << 16);
    if (threads > 1) return voxel_filter_threaded(points, inv, ext, static_cast<std::int32_t>(e), bits, threads);
    return voxel_filter_with<std::uint32_t>(points, inv, ext, static_cast<std::int32_t>(e), bits);
  }
  return voxel_filter_with<std::uint64_t>(points, inv, ext, std::int32_t(1) << 20, 21);
}

}  // namespace edgescene::sensor::cloud
