#pragma once
// Voxel indices and their packed 64-bit hash keys.
//
// Integer voxel indices are unbounded in the sense that matters: 21 bits per axis give ±2^20 voxels,
// ±104 km at 10 cm, so no point a sensor can see aliases (the original folds everything into a 30 m cube
// with no bounds check, docs/reference/original-system.md §4.4). Points whose index would leave that range are rejected
// by the callers and counted, never wrapped.
#include <Eigen/Core>
#include <cmath>
#include <cstdint>

namespace edgescene::map {

using VoxelKey = std::uint64_t;
using VoxelIndex = Eigen::Vector3i;

inline constexpr int kKeyBits = 21;
inline constexpr std::int32_t kIndexMin = -(1 << (kKeyBits - 1));
inline constexpr std::int32_t kIndexMax = (1 << (kKeyBits - 1)) - 1;

inline bool index_in_range(std::int64_t x, std::int64_t y, std::int64_t z) {
  return x >= kIndexMin && x <= kIndexMax && y >= kIndexMin && y <= kIndexMax && z >= kIndexMin && z <= kIndexMax;
}

inline VoxelKey pack_key(std::int32_t x, std::int32_t y, std::int32_t z) {
  constexpr std::uint64_t kMask = (1ull << kKeyBits) - 1, kOff = 1ull << (kKeyBits - 1);
  return ((static_cast<std::uint64_t>(x) + kOff) & kMask) |
         (((static_cast<std::uint64_t>(y) + kOff) & kMask) << kKeyBits) |
         (((static_cast<std::uint64_t>(z) + kOff) & kMask) << (2 * kKeyBits));
}
inline VoxelKey pack_key(const VoxelIndex& v) { return pack_key(v.x(), v.y(), v.z()); }

inline VoxelIndex unpack_key(VoxelKey k) {
  constexpr std::uint64_t kMask = (1ull << kKeyBits) - 1;
  constexpr std::int32_t kOff = 1 << (kKeyBits - 1);
  return {static_cast<std::int32_t>(k & kMask) - kOff, static_cast<std::int32_t>((k >> kKeyBits) & kMask) - kOff,
          static_cast<std::int32_t>((k >> (2 * kKeyBits)) & kMask) - kOff};
}

/// floor(x) as an integer for |x| < 2^31, without a libm call (the x86-64 baseline has no SSE4.1 round).
inline std::int64_t floor_to_int(double x) {
  const auto i = static_cast<std::int64_t>(x);  // truncates toward zero
  return i - (static_cast<double>(i) > x);
}

/// Index of the voxel containing p (voxel i spans [i·res, (i+1)·res)). The caller checks the range.
template <typename Vec3>
inline VoxelIndex voxel_index(const Vec3& p, double inv_resolution) {
  return {static_cast<std::int32_t>(std::floor(p.x() * inv_resolution)),
          static_cast<std::int32_t>(std::floor(p.y() * inv_resolution)),
          static_cast<std::int32_t>(std::floor(p.z() * inv_resolution))};
}

inline Eigen::Vector3d voxel_center(const VoxelIndex& v, double resolution) {
  return (v.cast<double>() + Eigen::Vector3d::Constant(0.5)) * resolution;
}

}  // namespace edgescene::map
