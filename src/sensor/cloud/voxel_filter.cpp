#include "sensor/cloud/voxel_filter.hpp"

#include <bit>
#include <cmath>
#include <cstdint>

namespace edgescene::sensor::cloud {
namespace {

struct Accum {
  double x = 0, y = 0, z = 0;
  std::uint32_t n = 0;
};

// Open addressing with linear probing; key 0 is never produced (offset keeps every field ≥ 1).
class KeyTable {
 public:
  explicit KeyTable(std::size_t expected) { resize(std::bit_ceil(std::max<std::size_t>(1024, expected * 2))); }
  std::uint32_t find_or_insert(std::uint64_t key, std::uint32_t next_index) {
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
  std::size_t hash(std::uint64_t k) const { return static_cast<std::size_t>((k * 0x9E3779B97F4A7C15ull) >> shift_); }
  void resize(std::size_t cap) {
    keys_.assign(cap, 0);
    vals_.assign(cap, 0);
    mask_ = cap - 1;
    shift_ = 64 - std::countr_zero(cap);
    size_ = 0;
  }
  void grow() {
    std::vector<std::uint64_t> k = std::move(keys_);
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
  std::vector<std::uint64_t> keys_;
  std::vector<std::uint32_t> vals_;
  std::size_t mask_ = 0, size_ = 0;
  int shift_ = 64;
};

// floor(x) for |x| < 2^31 without a libm call (std::floor is one on baseline x86-64): truncate, then
// step down for negative non-integers. Bit-identical to std::floor on that range.
inline std::int64_t floor_int(float x) {
  const auto t = static_cast<std::int32_t>(x);
  return t - static_cast<std::int32_t>(x < static_cast<float>(t));
}

}  // namespace

std::vector<Eigen::Vector3f> voxel_filter(std::span<const Eigen::Vector3f> points, const VoxelFilterOptions& o) {
  const float inv = static_cast<float>(1.0 / o.voxel);
  const float ext = static_cast<float>(o.half_extent);
  const std::int64_t off = std::int64_t(1) << 20;  // cells in [−2^20, 2^20) → 21 bits each
  std::vector<Accum> acc;
  acc.reserve(points.size() / 8 + 16);
  KeyTable table(points.size() / 8);
  std::uint64_t last_key = 0;
  std::uint32_t last = 0;
  // The current voxel's sums live in registers while consecutive points share it (written back on a
  // change): the same additions in the same order as summing into acc[last], without a store-to-load
  // dependency through memory per point.
  Accum cur;
  for (const Eigen::Vector3f& p : points) {
    if (!(std::abs(p.x()) < ext && std::abs(p.y()) < ext && std::abs(p.z()) < ext)) continue;  // NaN too
    const std::uint64_t kx = static_cast<std::uint64_t>(floor_int(p.x() * inv) + off);
    const std::uint64_t ky = static_cast<std::uint64_t>(floor_int(p.y() * inv) + off);
    const std::uint64_t kz = static_cast<std::uint64_t>(floor_int(p.z() * inv) + off);
    const std::uint64_t key = (kx << 42) | (ky << 21) | kz;
    if (key != last_key) {
      if (last_key != 0) acc[last] = cur;
      last = table.find_or_insert(key, static_cast<std::uint32_t>(acc.size()));
      if (last == acc.size()) acc.emplace_back();
      cur = acc[last];
      last_key = key;
    }
    cur.x += p.x();
    cur.y += p.y();
    cur.z += p.z();
    ++cur.n;
  }
  if (last_key != 0) acc[last] = cur;
  std::vector<Eigen::Vector3f> out;
  out.reserve(acc.size());
  for (const Accum& a : acc)
    out.emplace_back(static_cast<float>(a.x / a.n), static_cast<float>(a.y / a.n), static_cast<float>(a.z / a.n));
  return out;
}

}  // namespace edgescene::sensor::cloud
