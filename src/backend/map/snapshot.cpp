#include "backend/map/snapshot.hpp"

#include <fcntl.h>
#include <unistd.h>
#include <zlib.h>

#include <bit>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>

namespace edgescene::map {

static_assert(std::endian::native == std::endian::little, "snapshot encoding assumes a little-endian host");

namespace {

// CRC-32 (IEEE 802.3), zlib's.
std::uint32_t checksum(std::span<const std::uint8_t> data) {
  return static_cast<std::uint32_t>(crc32_z(0L, data.data(), data.size()));
}

constexpr char kMagic[8] = {'E', 'S', 'V', 'O', 'X', 'M', 'A', 'P'};
// magic, version, header size | resolution f64 | classes u32, floor, hit, miss, max_occ f32, max_points
// i32, frame u32 | voxels u64
constexpr std::size_t kHeaderBytes = 8 + 4 + 4 + 8 + 4 + 4 * 4 + 4 + 4 + 8;
constexpr std::size_t kFixedRecordBytes = 8 + 2 + 2 + 1 + 1 + 3 * 4 + 6 * 4;

struct Writer {
  std::vector<std::uint8_t>& out;
  template <typename T>
  void put(const T& v) {
    const std::size_t n = out.size();
    out.resize(n + sizeof(T));
    std::memcpy(out.data() + n, &v, sizeof(T));
  }
};

struct Reader {
  std::span<const std::uint8_t> in;
  std::size_t pos = 0;
  template <typename T>
  T get() {
    T v;
    std::memcpy(&v, in.data() + pos, sizeof(T));
    pos += sizeof(T);
    return v;
  }
};

[[noreturn]] void refuse(const std::string& why) { throw std::runtime_error("map snapshot refused: " + why); }

}  // namespace

std::vector<std::uint8_t> encode_snapshot(const VoxelMap& map) {
  const VoxelMapOptions& o = map.options();
  const std::size_t record = kFixedRecordBytes + 2 * static_cast<std::size_t>(o.num_classes);
  std::vector<std::uint8_t> out;
  out.reserve(kHeaderBytes + record * map.size() + 4);
  Writer w{out};
  for (char c : kMagic) w.put(c);
  w.put(kSnapshotVersion);
  w.put(static_cast<std::uint32_t>(kHeaderBytes));
  w.put(o.resolution);
  w.put(static_cast<std::uint32_t>(o.num_classes));
  w.put(o.log_prob_floor);
  w.put(o.hit);
  w.put(o.miss);
  w.put(o.max_occupancy);
  w.put(static_cast<std::int32_t>(o.max_points));
  w.put(map.frame());
  w.put(static_cast<std::uint64_t>(map.size()));
  for (VoxelMap::Slot s = 0; s < map.size(); ++s) {
    const VoxelState& st = map.state(s);
    const VoxelGeometry& g = map.geometry(s);
    w.put(map.key(s));
    w.put(st.occupancy);
    w.put(st.count);
    w.put(st.flags);
    w.put(std::uint8_t{0});
    for (int k = 0; k < 3; ++k) w.put(g.mean[k]);
    for (float c : g.scatter) w.put(c);
    for (std::uint16_t c : map.codes(s)) w.put(c);
  }
  w.put(checksum(out));
  return out;
}

VoxelMap decode_snapshot(std::span<const std::uint8_t> bytes) {
  if (bytes.size() < kHeaderBytes + 4)
    refuse("truncated (" + std::to_string(bytes.size()) + " bytes, header needs " + std::to_string(kHeaderBytes + 4) +
           ")");
  if (std::memcmp(bytes.data(), kMagic, 8) != 0) refuse("not a map snapshot (bad magic)");
  Reader r{bytes, 8};
  const auto version = r.get<std::uint32_t>();
  if (version != kSnapshotVersion)
    refuse("version " + std::to_string(version) + ", this build reads version " + std::to_string(kSnapshotVersion));
  if (r.get<std::uint32_t>() != kHeaderBytes) refuse("unexpected header size");
  VoxelMapOptions o;
  o.resolution = r.get<double>();
  o.num_classes = static_cast<int>(r.get<std::uint32_t>());
  o.log_prob_floor = r.get<float>();
  o.hit = r.get<float>();
  o.miss = r.get<float>();
  o.max_occupancy = r.get<float>();
  o.max_points = r.get<std::int32_t>();
  const auto frame = r.get<std::uint32_t>();
  const auto n = r.get<std::uint64_t>();
  if (o.num_classes < 1 || o.num_classes > 1024) refuse("class count " + std::to_string(o.num_classes));
  const std::size_t record = kFixedRecordBytes + 2 * static_cast<std::size_t>(o.num_classes);
  if (n > (bytes.size() - kHeaderBytes) / record) refuse("truncated: header promises " + std::to_string(n) + " voxels");
  const std::size_t expected = kHeaderBytes + record * n + 4;
  if (bytes.size() != expected)
    refuse((bytes.size() < expected ? "truncated: " : "trailing bytes: ") + std::to_string(bytes.size()) +
           " bytes, expected " + std::to_string(expected));
  std::uint32_t stored_crc;
  std::memcpy(&stored_crc, bytes.data() + expected - 4, 4);
  if (checksum(bytes.first(expected - 4)) != stored_crc) refuse("checksum mismatch (the file is corrupt)");

  VoxelMap map = [&] {
    try {
      return VoxelMap(o);
    } catch (const std::exception& e) {
      refuse(std::string("invalid options: ") + e.what());
    }
  }();
  map.reserve(n);
  map.set_frame(frame);
  for (std::uint64_t i = 0; i < n; ++i) {
    const auto key = r.get<VoxelKey>();
    bool fresh = false;
    const VoxelMap::Slot s = map.find_or_insert_key(key, &fresh);
    if (!fresh) refuse("duplicate voxel key");
    VoxelState& st = map.state(s);
    st.occupancy = r.get<std::int16_t>();
    st.count = r.get<std::uint16_t>();
    st.flags = r.get<std::uint8_t>();
    r.get<std::uint8_t>();
    VoxelGeometry g;
    for (int k = 0; k < 3; ++k) g.mean[k] = r.get<float>();
    for (float& c : g.scatter) c = r.get<float>();
    map.set_geometry(s, g);
    for (std::uint16_t& c : map.codes(s)) c = r.get<std::uint16_t>();
  }
  return map;
}

void save_snapshot(const VoxelMap& map, const std::filesystem::path& path) {
  write_snapshot(encode_snapshot(map), path);
}

void write_snapshot(std::span<const std::uint8_t> bytes, const std::filesystem::path& path) {
  // Temporary in the same folder (rename is atomic only within one file system), fsync'd before the
  // rename and the folder fsync'd after it: a kill -9 or power loss at any point leaves either the
  // previous snapshot or the new one, never a torn file under `path`.
  const std::filesystem::path tmp = path.string() + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error("cannot write map snapshot " + tmp.string() + ": " + std::strerror(errno));
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const std::string why = std::strerror(errno);
      ::close(fd);
      std::filesystem::remove(tmp);
      throw std::runtime_error("write failed: " + tmp.string() + ": " + why);
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    std::filesystem::remove(tmp);
    throw std::runtime_error("fsync failed: " + tmp.string() + ": " + std::strerror(errno));
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw std::runtime_error("cannot rename " + tmp.string() + " to " + path.string() + ": " + ec.message());
  const std::filesystem::path dir = path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
  if (const int d = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
      d >= 0) {  // the rename itself made durable
    ::fsync(d);
    ::close(d);
  }
}

void load_snapshot(const std::filesystem::path& path, VoxelMap* map) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error("cannot open map snapshot " + path.string());
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  try {
    VoxelMap loaded = decode_snapshot(bytes);  // throws before *map is touched
    *map = std::move(loaded);
  } catch (const std::runtime_error& e) {  // the reason, with the file it came from
    throw std::runtime_error(path.string() + ": " + e.what());
  }
}

}  // namespace edgescene::map
