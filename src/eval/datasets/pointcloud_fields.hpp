#pragma once
// The parts the PLY and PCD readers share (pointcloud_io.cpp): errors with the file name, header
// numbers and lines, scalar types, field roles, and storing a decoded value into the cloud. Inline:
// decode() and store() run once per value of a file.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "eval/datasets/pointcloud_io.hpp"

namespace edgescene::eval::pointcloud_detail {

[[noreturn]] inline void fail(const std::filesystem::path& p, const std::string& why) {
  throw std::runtime_error(p.string() + ": " + why);
}

inline std::vector<std::uint8_t> slurp(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  if (!f) fail(p, "cannot open");
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

// Header numbers: a clear error with the file name instead of std::stoi's bare "stoi".
inline long long header_int(const std::filesystem::path& p, const std::string& key, const std::string& v, long long lo,
                            long long hi) {
  std::size_t used = 0;
  long long x = 0;
  try {
    x = std::stoll(v, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != v.size()) fail(p, key + " '" + v + "' is not an integer");
  if (x < lo || x > hi) fail(p, key + " " + v + " is outside " + std::to_string(lo) + ".." + std::to_string(hi));
  return x;
}

// Casting a NaN or out-of-range double to an integer is undefined: values that become integers go
// through these. An ascii packed colour is the integer whose bits hold 0x00RRGGBB.
inline std::uint32_t packed_colour_bits(double v, const std::filesystem::path& p) {
  if (!(v >= 0 && v <= 4294967295.0)) fail(p, "packed rgb value " + std::to_string(v) + " is not a 32-bit colour");
  return static_cast<std::uint32_t>(v);
}
inline std::size_t list_length(double v, const std::filesystem::path& p, const std::string& element) {
  if (!(v >= 0 && v <= 1e9)) fail(p, "list length " + std::to_string(v) + " in element " + element);
  return static_cast<std::size_t>(v);
}

// Element counts are checked against the bytes the file actually has before anything is allocated:
// a corrupt or hostile header must not make the reader ask for gigabytes.
inline void check_fits(const std::filesystem::path& p, std::size_t count, std::size_t min_bytes_each,
                       std::size_t available, const std::string& what) {
  if (min_bytes_each > 0 && count > available / min_bytes_each)
    fail(p, what + ": the header promises " + std::to_string(count) + " points of at least " +
                std::to_string(min_bytes_each) + " bytes, the file has " + std::to_string(available) +
                " bytes of data");
}

// Scalar types of both formats, as (size, kind) where kind is i(nt), u(nsigned) or f(loat).
struct Scalar {
  int size = 0;
  char kind = 'f';
};

inline bool ply_type(const std::string& t, Scalar* s) {
  static const std::pair<const char*, Scalar> kTypes[] = {
      {"char", {1, 'i'}},  {"int8", {1, 'i'}},    {"uchar", {1, 'u'}},  {"uint8", {1, 'u'}},
      {"short", {2, 'i'}}, {"int16", {2, 'i'}},   {"ushort", {2, 'u'}}, {"uint16", {2, 'u'}},
      {"int", {4, 'i'}},   {"int32", {4, 'i'}},   {"uint", {4, 'u'}},   {"uint32", {4, 'u'}},
      {"float", {4, 'f'}}, {"float32", {4, 'f'}}, {"double", {8, 'f'}}, {"float64", {8, 'f'}}};
  for (const auto& [name, sc] : kTypes)
    if (t == name) return *s = sc, true;
  return false;
}

inline double decode(const std::uint8_t* p, Scalar s, bool big_endian) {
  std::uint8_t b[8];
  std::memcpy(b, p, s.size);
  if (big_endian) std::reverse(b, b + s.size);
  switch (s.kind) {
    case 'f':
      if (s.size == 4) return std::bit_cast<float>(*reinterpret_cast<std::uint32_t*>(b));
      return std::bit_cast<double>(*reinterpret_cast<std::uint64_t*>(b));
    case 'u':
      if (s.size == 1) return b[0];
      if (s.size == 2) return *reinterpret_cast<std::uint16_t*>(b);
      if (s.size == 4) return *reinterpret_cast<std::uint32_t*>(b);
      return static_cast<double>(*reinterpret_cast<std::uint64_t*>(b));
    default:
      if (s.size == 1) return static_cast<std::int8_t>(b[0]);
      if (s.size == 2) return *reinterpret_cast<std::int16_t*>(b);
      if (s.size == 4) return *reinterpret_cast<std::int32_t*>(b);
      return static_cast<double>(*reinterpret_cast<std::int64_t*>(b));
  }
}

// Which role a named field plays.
enum Role { kNone, kX, kY, kZ, kR, kG, kB, kPackedRgb, kLabel, kProb };
inline Role role_of(const std::string& n) {
  if (n == "x") return kX;
  if (n == "y") return kY;
  if (n == "z") return kZ;
  if (n == "red" || n == "r") return kR;
  if (n == "green" || n == "g") return kG;
  if (n == "blue" || n == "b") return kB;
  if (n == "rgb" || n == "rgba") return kPackedRgb;
  if (n == "label" || n == "class" || n == "semantic" || n == "category") return kLabel;
  if (n == "prob" || n == "probability" || n == "confidence") return kProb;
  return kNone;
}

struct Field {
  std::string name;
  Role role = kNone;
  Scalar type;
  int count = 1;
  std::size_t offset = 0;  // within a record (PLY binary, PCD binary)
  bool list = false;       // PLY list property (only allowed in elements we skip)
  Scalar list_count;
};

inline void finish_fields(const std::vector<Field>& fields, const std::filesystem::path& p, bool* color, bool* label,
                          bool* prob) {
  bool x = false, y = false, z = false;
  for (const auto& f : fields) {
    x |= f.role == kX;
    y |= f.role == kY;
    z |= f.role == kZ;
    // Any colour channel makes the colours (a missing one reads 0): store() writes each one it meets.
    *color |= f.role == kR || f.role == kG || f.role == kB || f.role == kPackedRgb;
    *label |= f.role == kLabel;
    *prob |= f.role == kProb;
  }
  if (!x || !y || !z) fail(p, "no x/y/z fields");
}

// Stores one decoded field value into point i.
inline void store(PointCloudData& c, std::size_t i, const Field& f, double v, const std::uint8_t* raw) {
  switch (f.role) {
    case kX:
      c.points[i].x() = static_cast<float>(v);
      break;
    case kY:
      c.points[i].y() = static_cast<float>(v);
      break;
    case kZ:
      c.points[i].z() = static_cast<float>(v);
      break;
    case kR:
      c.colors[i][0] = static_cast<std::uint8_t>(std::clamp(v, 0.0, 255.0));
      break;
    case kG:
      c.colors[i][1] = static_cast<std::uint8_t>(std::clamp(v, 0.0, 255.0));
      break;
    case kB:
      c.colors[i][2] = static_cast<std::uint8_t>(std::clamp(v, 0.0, 255.0));
      break;
    case kPackedRgb: {  // PCL packs 0x00RRGGBB (or AARRGGBB) into 4 bytes, stored as F or U
      std::uint32_t u;
      std::memcpy(&u, raw, 4);
      c.colors[i] = {static_cast<std::uint8_t>(u >> 16), static_cast<std::uint8_t>(u >> 8),
                     static_cast<std::uint8_t>(u)};
      break;
    }
    case kLabel:
      // No class (−1) for NaN, as for a label beyond int: no taxonomy has such a class.
      c.labels[i] =
          v >= std::numeric_limits<int>::min() && v <= std::numeric_limits<int>::max() ? static_cast<int>(v) : -1;
      break;
    case kProb:
      c.probs[i] = static_cast<float>(v);
      break;
    default:
      break;
  }
}

inline void allocate(PointCloudData& c, std::size_t n, bool color, bool label, bool prob) {
  c.points.assign(n, Eigen::Vector3f::Zero());
  if (color) c.colors.assign(n, {0, 0, 0});
  if (label) c.labels.assign(n, -1);
  if (prob) c.probs.assign(n, 0.f);
}

// The next header line of either format (without its '\n' and a trailing '\r'), from bytes[pos];
// advances pos past it. A header that runs to the end of the file is an error.
inline std::string next_header_line(const std::vector<std::uint8_t>& bytes, std::size_t& pos,
                                    const std::filesystem::path& path) {
  const std::size_t start = pos;
  while (pos < bytes.size() && bytes[pos] != '\n') ++pos;
  if (pos >= bytes.size()) fail(path, "truncated header");
  std::string s(bytes.begin() + start, bytes.begin() + pos);
  ++pos;
  if (!s.empty() && s.back() == '\r') s.pop_back();
  return s;
}

}  // namespace edgescene::eval::pointcloud_detail
