#pragma once
// Free-space rays of one frame, with shared ray prefixes (Voxblox's "fast" integrator idea).
//
// Rays from one sensor origin converge towards it, so near the sensor most of a frame's traversal work
// repeats what earlier rays of the same frame already did. In the fast mode each ray walks from its
// endpoint back towards the origin and stops once it has met `max_consecutive` voxels in a row that
// earlier rays of this frame already walked (Voxblox: max_consecutive_ray_collisions). This is an
// approximation — a ray may stop beside, not on, the voxels its own tail would have crossed; the
// measured effect is in docs/map.md. The exact mode walks every ray from the origin to its endpoint.
// Either way, voxels inside blocks that the map's filter proves empty are jumped, not visited.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "backend/map/ray_traversal.hpp"
#include "backend/map/voxel_key.hpp"

namespace edgescene::map {

/// Per-frame set of walked voxels: a wrapped 256³ bitset (4×4×4 bricks per word, 2 MiB), cleared word by
/// word after each frame. Alias-free for rays shorter than 12.7 m at 10 cm (the 12 m range limit); a
/// longer ray may alias, which only makes it stop earlier.
class WalkedSet {
 public:
  /// Allocates the bitset on first use (one-shot integrations in exact mode never pay for it).
  void ensure() {
    if (words_.empty()) words_.assign(kWords * kWords * kWords, 0);
  }
  /// Marks (x, y, z); returns whether it was already marked.
  bool test_and_set(std::int32_t x, std::int32_t y, std::int32_t z) {
    const std::uint32_t w = static_cast<std::uint32_t>(((x >> 2) & (kWords - 1)) | (((y >> 2) & (kWords - 1)) << 6) |
                                                       (((z >> 2) & (kWords - 1)) << 12));
    const std::uint64_t bit = 1ull << ((x & 3) | ((y & 3) << 2) | ((z & 3) << 4));
    std::uint64_t& word = words_[w];
    if (word & bit) return true;
    if (word == 0) dirty_.push_back(w);
    word |= bit;
    return false;
  }
  void clear() {
    for (std::uint32_t w : dirty_) words_[w] = 0;
    dirty_.clear();
  }

 private:
  static constexpr int kWords = 64;  // 64 words of 4 voxels per axis
  std::vector<std::uint64_t> words_;
  std::vector<std::uint32_t> dirty_;
};

struct FreeSpaceOptions {
  /// How a frame's free space is found (docs/map.md, docs/decisions.md):
  /// - kCrossings: per stored voxel in view, the rays whose direction falls into its footprint are tested
  ///   against its box (RayBundle). The same voxels as the full traversal, up to exact ties; the cost
  ///   follows the stored voxels in view, not the rays' length.
  /// - kWalks: every ray is walked (Amanatides–Woo), with or without shared prefixes below.
  /// - kAuto (default): crossings, unless the map holds so many voxels that scanning them would cost
  ///   more than walking (map voxels > auto_scan_factor × the frame's summed ray length, in voxels), or
  ///   the rays do not fit one central projection (a panoramic cloud).
  enum class Method { kAuto, kCrossings, kWalks };
  Method method = Method::kAuto;
  /// kAuto's break-even, in map voxels per voxel of summed ray length. Measured: scanning and rejecting a
  /// stored voxel out of reach costs ≈ 3 ns (0.30 / 1.14 ms for 100 k / 400 k such voxels), a walk step
  /// ≈ 3.3 ns (the traversal floor of the bench frame).
  double auto_scan_factor = 1.0;
  /// Walks only. false: full traversal of every ray (exact); true: shared prefixes, stop after
  /// max_consecutive already-walked voxels (approximate, faster). Measured in docs/map.md.
  bool shared_prefixes = true;
  int max_consecutive = 8;  ///< measured (docs/map.md): the smallest N that keeps the moved-chair test
};

/// Casts one ray per endpoint voxel from `origin` (voxel units): begin(endpoint) before each ray, then
/// visit(x, y, z) for the voxels between
/// the origin (its voxel included) and the endpoint (excluded), skipping blocks where empty(bx, by, bz)
/// holds. Returns the voxels covered (visited + jumped; the voxels a stopped ray did not reach are not
/// counted).
template <int Shift, typename Begin, typename Empty, typename Visit>
std::size_t cast_free_space(const Eigen::Vector3d& origin, const std::vector<VoxelIndex>& endpoints,
                            const FreeSpaceOptions& options, WalkedSet& walked, Begin&& begin, Empty&& empty,
                            Visit&& visit) {
  std::size_t covered = 0;
  if (!options.shared_prefixes) {
    for (const VoxelIndex& e : endpoints) {
      begin(e);
      covered += traverse_skipping<Shift>(origin, e, empty, visit);
    }
    return covered;
  }
  walked.ensure();
  const Eigen::Vector3i o(static_cast<std::int32_t>(floor_to_int(origin.x())),
                          static_cast<std::int32_t>(floor_to_int(origin.y())),
                          static_cast<std::int32_t>(floor_to_int(origin.z())));
  for (const VoxelIndex& e : endpoints) {
    begin(e);
    // Back from the endpoint's centre to the true origin: the same segment as the exact walk.
    const Eigen::Vector3d from = e.cast<double>() + Eigen::Vector3d::Constant(0.5);
    int run = 0;
    bool first = true, stopped = false;
    covered += traverse_skipping<Shift>(from, origin, o, empty, [&](std::int32_t x, std::int32_t y, std::int32_t z) {
      if (first) {  // the endpoint itself is a hit, not free space
        first = false;
        return true;
      }
      if (walked.test_and_set(x, y, z)) {
        if (++run >= options.max_consecutive) return stopped = true, false;
        return true;
      }
      run = 0;
      return visit(x, y, z);
    });
    // The walk excludes its last voxel, the origin's: visit it like the exact walk does.
    if (!stopped && e != o && !empty(o.x() >> Shift, o.y() >> Shift, o.z() >> Shift) &&
        !walked.test_and_set(o.x(), o.y(), o.z()))
      visit(o.x(), o.y(), o.z());
  }
  walked.clear();
  return covered;
}

}  // namespace edgescene::map
