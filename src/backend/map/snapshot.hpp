#pragma once
// Map snapshots: the whole map in one versioned, checksummed binary blob.
//
// Layout (little-endian): magic "ESVOXMAP", u32 version, u32 header bytes, the options (resolution,
// classes, floor, occupancy model, point cap), u32 frame counter, u64 voxel count; then per voxel
// key u64, occupancy i16, count u16, flags u8, pad u8, mean 3×f32, scatter 6×f32, C × u16 class codes;
// then a CRC-32 of everything before it. Decoding checks magic, version, size and CRC before it builds
// anything, and builds into a fresh map: a corrupt or truncated file is refused, never half-loaded.
#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

#include "backend/map/voxel_map.hpp"

namespace edgescene::map {

inline constexpr std::uint32_t kSnapshotVersion = 1;

std::vector<std::uint8_t> encode_snapshot(const VoxelMap& map);
/// Throws std::runtime_error with the reason (bad magic, version, truncated, checksum mismatch, …).
VoxelMap decode_snapshot(std::span<const std::uint8_t> bytes);

/// File adapters. save writes `path`.tmp, fsyncs it, renames it over `path` and fsyncs the folder: a
/// crash (kill -9, power loss) at any point leaves the previous snapshot or the new one, never a torn
/// file. load replaces `*map` only after the whole file decoded; its errors name the file.
void save_snapshot(const VoxelMap& map, const std::filesystem::path& path);
/// The file half of save_snapshot, for bytes from encode_snapshot (a writer thread may do it while the
/// map goes on changing).
void write_snapshot(std::span<const std::uint8_t> bytes, const std::filesystem::path& path);
void load_snapshot(const std::filesystem::path& path, VoxelMap* map);

}  // namespace edgescene::map
