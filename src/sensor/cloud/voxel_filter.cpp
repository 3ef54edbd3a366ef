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

constexpr std::size_t kMinPointsPerThread = 1 << 16;  // below, a thread start is not worth it

struct Accum {
  double x = 0, y = 0, z = 0;
  std::uint32_t n = 0;
  // One definition for the pass and the merge's re-scan: both must add in the same arithmetic.
  void add(const Eigen::Vector3f& p) {
    x += p.x();
    y += p.y();
    z += p.z();
    ++n;
  }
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
  static constexpr std::uint32_t kNone = 0xffffffffu;
  void prefetch(Key key) const {
    const std::size_t h = hash(key);
    __builtin_prefetch(keys_.data() + h);
    __builtin_prefetch(vals_.data() + h);
  }
  std::uint32_t find(Key key) const {
    for (std::size_t h = hash(key);; h = (h + 1) & mask_) {
      if (keys_[h] == key) return vals_[h];
      if (keys_[h] == 0) return kNone;
    }
  }

 private:
  // Fibonacci hashing: the product's top bits depend on every key bit (the low bits would ignore x).
  std::size_t hash(Key k) const {
    return static_cast<std::size_t>((std::uint64_t(k) * 0x9E3779B97F4A7C15ull) >> shift_);
  }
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
    const Key kx = static_cast<Key>(Wide(floor_int(x * inv)) + off),
              ky = static_cast<Key>(Wide(floor_int(y * inv)) + off);
    const Key kz = static_cast<Key>(Wide(floor_int(z * inv)) + off);
    out[i] = in ? static_cast<Key>((kx << (2 * bits)) | (ky << bits) | kz) : Key(0);
  }
}

// The voxels of points [begin, end): their sums in order of first occurrence, the table from key to
// voxel number, and (kKeys, for the merge) each voxel's key. Cache-line aligned: two threads fill two of
// them side by side, and their vector headers sharing a line cost more than the second thread gained.
template <class Key>
struct alignas(64) Partial {
  std::vector<Accum> acc;
  std::vector<Key> keys;
  KeyTable<Key> table;
  explicit Partial(std::size_t expected) : table(expected) { acc.reserve(expected + 16); }
};

template <bool kKeys, class Key>
void accumulate(std::span<const Eigen::Vector3f> points, std::size_t begin, std::size_t end, float inv, float ext,
                std::int32_t off, int bits, Partial<Key>& out) {
  Key last_key = 0;
  std::uint32_t last = 0;
  // The current voxel's sums live in registers while consecutive points share it (written back on a
  // change): the same additions in the same order as summing into acc[last], without a store-to-load
  // dependency through memory per point. Keys are computed a chunk at a time (L1-sized buffer).
  Accum cur;
  std::array<Key, kChunk> keys;
  for (std::size_t c0 = begin; c0 < end; c0 += kChunk) {
    const std::size_t m = std::min(kChunk, end - c0);
    const Eigen::Vector3f* p = points.data() + c0;
    chunk_keys(p, m, inv, ext, off, bits, keys.data());
    for (std::size_t i = 0; i < m; ++i) {
      const Key key = keys[i];
      if (key == 0) continue;  // outside the cube or NaN
      if (key != last_key) {
        if (last_key != 0) out.acc[last] = cur;
        last = out.table.find_or_insert(key, static_cast<std::uint32_t>(out.acc.size()));
        if (last == out.acc.size()) {
          out.acc.emplace_back();
          if constexpr (kKeys) out.keys.push_back(key);
        }
        cur = out.acc[last];
        last_key = key;
      }
      cur.add(p[i]);
    }
  }
  if (last_key != 0) out.acc[last] = cur;
}

// With two threads the points are split in two halves, each summed as above, and then merged so that
// the result is the single-threaded one to the bit, by construction:
// - a voxel seen only in the first half has the same sums;
// - one first seen in the second half starts from zero there, as it does in one pass;
// - a voxel seen in both halves continues from the first half's sums: its points in the second half are
//   re-added in order (a short re-scan: such voxels straddle the boundary rows).
// The order of first occurrence is kept too: the first half's voxels, then the second half's new ones.
// The re-scan reads the second half only up to the last point of a shared voxel: for a depth image, the
// rows at the boundary (768 points on the bench frame). (A split by key range, where every thread scans
// all points, was slower than one thread: docs/sensor.md.)
template <class Key>
std::vector<Eigen::Vector3f> voxel_filter_with(std::span<const Eigen::Vector3f> points, float inv, float ext,
                                               std::int32_t off, int bits, int threads) {
  const std::size_t n = points.size();
  std::vector<Accum> acc;
  if (threads < 2) {
    Partial<Key> all(n / 8);
    accumulate<false>(points, 0, n, inv, ext, off, bits, all);
    acc = std::move(all.acc);
  } else {
    const std::size_t h = n / 2 / kChunk * kChunk;
    Partial<Key> first(h / 8), second((n - h) / 8);
    run_slices(2, [&](int s) {
      if (s == 0)
        accumulate<false>(points, 0, h, inv, ext, off, bits, first);
      else
        accumulate<true>(points, h, n, inv, ext, off, bits, second);
    });
    acc = std::move(first.acc);
    acc.reserve(acc.size() + second.acc.size());
    // The shared voxels' second-half points are re-added below; `pending` counts them down, so the
    // re-scan stops after the last one. The table lookups are random accesses into ≈ 0.5 MB, so
    // they are prefetched 16 voxels ahead.
    std::vector<char> shared(acc.size(), 0);
    std::size_t pending = 0;
    for (std::size_t v = 0; v < second.acc.size(); ++v) {
      if (v + 16 < second.acc.size()) first.table.prefetch(second.keys[v + 16]);
      const std::uint32_t a = first.table.find(second.keys[v]);
      if (a == KeyTable<Key>::kNone) {
        acc.push_back(second.acc[v]);
      } else {
        shared[a] = 1;
        pending += second.acc[v].n;
      }
    }
    std::array<Key, kChunk> keys;
    for (std::size_t c0 = h; c0 < n && pending > 0; c0 += kChunk) {
      const std::size_t m = std::min(kChunk, n - c0);
      const Eigen::Vector3f* p = points.data() + c0;
      chunk_keys(p, m, inv, ext, off, bits, keys.data());
      for (std::size_t i = 0; i < m && pending > 0; ++i) {
        if (keys[i] == 0) continue;
        const std::uint32_t a = first.table.find(keys[i]);
        if (a == KeyTable<Key>::kNone || !shared[a]) continue;
        acc[a].add(p[i]);
        --pending;
      }
    }
  }
  std::vector<Eigen::Vector3f> out;
  out.reserve(acc.size());
  for (const Accum& a : acc)
    out.emplace_back(static_cast<float>(a.x / a.n), static_cast<float>(a.y / a.n), static_cast<float>(a.z / a.n));
  return out;
}

}  // namespace

std::vector<Eigen::Vector3f> voxel_filter(std::span<const Eigen::Vector3f> points, const VoxelFilterOptions& o,
                                          int threads) {
  threads = thread_count(threads, points.size(), kMinPointsPerThread);
  const float inv = static_cast<float>(1.0 / o.voxel);
  const float ext = static_cast<float>(o.half_extent);
  // 32-bit keys when three fields fit (the default ±10 m at 5 cm: 9 bits each), else 21-bit fields in
  // 64 bits (cells in [−2^20, 2^20)). Inside the cube floor(c · inv) lies in [−e − 1, e], e = ext · inv.
  const double e = std::ceil(static_cast<double>(ext) * static_cast<double>(inv)) + 2;
  const int bits = std::bit_width(static_cast<std::uint64_t>(2 * e + 2));
  if (3 * bits <= 32) {
    return voxel_filter_with<std::uint32_t>(points, inv, ext, static_cast<std::int32_t>(e), bits, threads);
  }
  return voxel_filter_with<std::uint64_t>(points, inv, ext, std::int32_t(1) << 20, 21, threads);
}

}  // namespace edgescene::sensor::cloud
