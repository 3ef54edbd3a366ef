#pragma once
// A spatially wrapped bit filter over voxel indices: "is any stored voxel possibly here?".
//
// Free-space rays visit ~10^6 voxels per frame, almost all of them not stored in the map. Answering
// those from the hash table costs a probe each (mapping_anchors.md §2.2: 13.8 ms find-only vs a 4.5 ms
// traversal floor). This filter answers them from a 512 KiB bitset instead: 256 × 256 × 64 cells that
// wrap around (a 25.6 × 25.6 × 6.4 m tile at 10 cm), stored as 4×4×4 bricks per 64-bit word so that a
// ray touches few words. A set bit means "maybe stored" (another voxel may alias to it, one tile
// away), a clear bit means "certainly not stored". The hash table stays the truth, so keys remain
// unbounded; aliasing only costs extra probes. Bits are not cleared on erase; the owner rebuilds the
// filter when enough stale bits have accumulated.
//
// A second, coarse level holds one bit per 8×8×8 block (same wrapped tile, 1 KiB): rays jump across
// blocks with no stored voxel instead of stepping through them (traverse_skipping in ray_traversal.hpp).
//
// A third level holds, per column tile of 16 × 16 voxels (all heights), a 64-bit mask of the z levels
// (z mod 64) that hold a stored voxel (32 × 32 tiles wrapped at 51.2 m, 8 KiB). A ray that crosses a
// tile at heights where nothing is stored jumps it (traverse_tiles): unlike the 8³ blocks, a floor or a
// table at another height in the same tile does not stop the jump. 16 × 16 measured against 8 × 8:
// the same in the furnished hall, faster in open space (docs/map.md).
#include <bit>
#include <cstdint>
#include <vector>

namespace edgescene::map {

class OccupancyFilter {
 public:
  static constexpr int kWordsX = 64, kWordsY = 64, kWordsZ = 16;  // 256 × 256 × 64 cells

  static constexpr int kBlockShift = 3;  // coarse blocks of 8³ voxels: 32 × 32 × 8 of them per tile
  static constexpr int kTileShift = 4;   // column tiles of 16 × 16 voxels: 32 × 32 of them, wrapped at 51.2 m

  OccupancyFilter() : words_(kWordsX * kWordsY * kWordsZ, 0), coarse_(32 * 32 * 8 / 64, 0), tiles_(32 * 32, 0) {}

  /// True when no stored voxel can lie in column tile (tx, ty) = (x, y) >> kTileShift at a height
  /// z_lo ≤ z ≤ z_hi (voxel indices, z_lo ≤ z_hi). Levels wrap at 64: a span of 64 or more asks for any level.
  bool tile_empty(std::int32_t tx, std::int32_t ty, std::int32_t z_lo, std::int32_t z_hi) const {
    const std::uint64_t m = tiles_[static_cast<std::uint32_t>((tx & 31) | ((ty & 31) << 5))];
    const std::int64_t span = static_cast<std::int64_t>(z_hi) - z_lo;
    if (span >= 63) return m == 0;
    const std::uint64_t run = (2ull << span) - 1;  // span + 1 levels
    return (m & std::rotl(run, static_cast<int>(z_lo & 63))) == 0;
  }

  /// True when no stored voxel can lie in coarse block (bx, by, bz) = voxel index >> kBlockShift.
  bool block_empty(std::int32_t bx, std::int32_t by, std::int32_t bz) const {
    const std::uint32_t b = block_bit(bx, by, bz);
    return ((coarse_[b >> 6] >> (b & 63)) & 1u) == 0;
  }

  static std::uint32_t word_of(std::int32_t x, std::int32_t y, std::int32_t z) {
    return static_cast<std::uint32_t>(((x >> 2) & (kWordsX - 1)) | (((y >> 2) & (kWordsY - 1)) << 6) |
                                      (((z >> 2) & (kWordsZ - 1)) << 12));
  }
  static std::uint64_t bit_of(std::int32_t x, std::int32_t y, std::int32_t z) {
    return 1ull << ((x & 3) | ((y & 3) << 2) | ((z & 3) << 4));
  }

  bool maybe(std::int32_t x, std::int32_t y, std::int32_t z) const {
    return (words_[word_of(x, y, z)] & bit_of(x, y, z)) != 0;
  }
  /// The 64-bit word of the 4×4×4 brick containing (x, y, z): 0 means the whole brick is empty.
  std::uint64_t word(std::int32_t x, std::int32_t y, std::int32_t z) const { return words_[word_of(x, y, z)]; }
  void set(std::int32_t x, std::int32_t y, std::int32_t z) {
    words_[word_of(x, y, z)] |= bit_of(x, y, z);
    const std::uint32_t b = block_bit(x >> kBlockShift, y >> kBlockShift, z >> kBlockShift);
    coarse_[b >> 6] |= 1ull << (b & 63);
    tiles_[static_cast<std::uint32_t>(((x >> kTileShift) & 31) | (((y >> kTileShift) & 31) << 5))] |= 1ull << (z & 63);
  }
  void clear() {
    std::fill(words_.begin(), words_.end(), 0);
    std::fill(coarse_.begin(), coarse_.end(), 0);
    std::fill(tiles_.begin(), tiles_.end(), 0);
  }
  std::size_t memory_bytes() const { return (words_.size() + coarse_.size() + tiles_.size()) * sizeof(std::uint64_t); }

 private:
  static std::uint32_t block_bit(std::int32_t bx, std::int32_t by, std::int32_t bz) {
    return static_cast<std::uint32_t>((bx & 31) | ((by & 31) << 5) | ((bz & 7) << 10));
  }
  std::vector<std::uint64_t> words_;
  std::vector<std::uint64_t> coarse_;
  std::vector<std::uint64_t> tiles_;
};

}  // namespace edgescene::map
