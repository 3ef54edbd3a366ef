#include "sensor/cloud/voxel_filter.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <type_traits>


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

}  // namespace

std::vector<Eigen::Vector3f> voxel_filter(std::span<const Eigen::Vector3f> points, const VoxelFilterOptions& o) {
  const float inv = static_cast<float>(1.0 / o.voxel);
  const float ext = static_cast<float>(o.half_extent);
  // 32-bit keys when three fields fit (the default ±10 m at 5 cm: 9 bits each), else 21-bit fields in
  // 64 bits (cells in [−2^20, 2^20)). Inside the cube floor(c · inv) lies in [−e − 1, e], e = ext · inv.
  const double e = std::ceil(static_cast<double>(ext) * static_cast<double>(inv)) + 2;
  const int bits = std::bit_width(static_cast<std::uint64_t>(2 * e + 2));
  if (3 * bits <= 32) {
    return voxel_filter_with<std::uint32_t>(points, inv, ext, static_cast<std::int32_t>(e), bits);
  }
  return voxel_filter_with<std::uint64_t>(points, inv, ext, std::int32_t(1) << 20, 21);
}

}  // namespace edgescene::sensor::cloud
