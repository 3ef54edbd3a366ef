#include "eval/datasets/pointcloud_io.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace edgescene::eval {

namespace {

[[noreturn]] void fail(const std::filesystem::path& p, const std::string& why) {
  throw std::runtime_error(p.string() + ": " + why);
}

std::vector<std::uint8_t> slurp(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  if (!f) fail(p, "cannot open");
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

// Header numbers: a clear error with the file name instead of std::stoi's bare "stoi".
long long header_int(const std::filesystem::path& p, const std::string& key, const std::string& v, long long lo, long long hi) {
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

// Element counts are checked against the bytes the file actually has before anything is allocated:
// a corrupt or hostile header must not make the reader ask for gigabytes.
void check_fits(const std::filesystem::path& p, std::size_t count, std::size_t min_bytes_each, std::size_t available,
                const std::string& what) {
  if (min_bytes_each > 0 && count > available / min_bytes_each)
    fail(p, what + ": the header promises " + std::to_string(count) + " points of at least " + std::to_string(min_bytes_each) +
                " bytes, the file has " + std::to_string(available) + " bytes of data");
}

// Scalar types of both formats, as (size, kind) where kind is i(nt), u(nsigned) or f(loat).
struct Scalar {
  int size = 0;
  char kind = 'f';
};

bool ply_type(const std::string& t, Scalar* s) {
  static const std::pair<const char*, Scalar> kTypes[] = {
      {"char", {1, 'i'}},   {"int8", {1, 'i'}},    {"uchar", {1, 'u'}},  {"uint8", {1, 'u'}},
      {"short", {2, 'i'}},  {"int16", {2, 'i'}},   {"ushort", {2, 'u'}}, {"uint16", {2, 'u'}},
      {"int", {4, 'i'}},    {"int32", {4, 'i'}},   {"uint", {4, 'u'}},   {"uint32", {4, 'u'}},
      {"float", {4, 'f'}},  {"float32", {4, 'f'}}, {"double", {8, 'f'}}, {"float64", {8, 'f'}}};
  for (const auto& [name, sc] : kTypes)
    if (t == name) return *s = sc, true;
  return false;
}

double decode(const std::uint8_t* p, Scalar s, bool big_endian) {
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
Role role_of(const std::string& n) {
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

void finish_fields(const std::vector<Field>& fields, const std::filesystem::path& p, bool* color, bool* label,
                   bool* prob) {
  bool x = false, y = false, z = false;
  for (const auto& f : fields) {
    x |= f.role == kX;
    y |= f.role == kY;
    z |= f.role == kZ;
    *color |= f.role == kR || f.role == kPackedRgb;
    *label |= f.role == kLabel;
    *prob |= f.role == kProb;
  }
  if (!x || !y || !z) fail(p, "no x/y/z fields");
}

// Stores one decoded field value into point i.
void store(PointCloudData& c, std::size_t i, const Field& f, double v, const std::uint8_t* raw) {
  switch (f.role) {
    case kX: c.points[i].x() = static_cast<float>(v); break;
    case kY: c.points[i].y() = static_cast<float>(v); break;
    case kZ: c.points[i].z() = static_cast<float>(v); break;
    case kR: c.colors[i][0] = static_cast<std::uint8_t>(std::clamp(v, 0.0, 255.0)); break;
    case kG: c.colors[i][1] = static_cast<std::uint8_t>(std::clamp(v, 0.0, 255.0)); break;
    case kB: c.colors[i][2] = static_cast<std::uint8_t>(std::clamp(v, 0.0, 255.0)); break;
    case kPackedRgb: {  // PCL packs 0x00RRGGBB (or AARRGGBB) into 4 bytes, stored as F or U
      std::uint32_t u;
      std::memcpy(&u, raw, 4);
      c.colors[i] = {static_cast<std::uint8_t>(u >> 16), static_cast<std::uint8_t>(u >> 8), static_cast<std::uint8_t>(u)};
      break;
    }
    case kLabel: c.labels[i] = std::isfinite(v) ? static_cast<int>(v) : -1; break;
    case kProb: c.probs[i] = static_cast<float>(v); break;
    default: break;
  }
}

void allocate(PointCloudData& c, std::size_t n, bool color, bool label, bool prob) {
  c.points.assign(n, Eigen::Vector3f::Zero());
  if (color) c.colors.assign(n, {0, 0, 0});
  if (label) c.labels.assign(n, -1);
  if (prob) c.probs.assign(n, 0.f);
}

}  // namespace

std::vector<std::uint8_t> lzf_decompress(const std::uint8_t* in, std::size_t in_size, std::size_t out_size) {
  std::vector<std::uint8_t> out(out_size);
  std::size_t ip = 0, op = 0;
  while (ip < in_size) {
    const unsigned ctrl = in[ip++];
    if (ctrl < 32) {  // literal run
      const std::size_t len = ctrl + 1;
      if (ip + len > in_size || op + len > out_size) throw std::runtime_error("lzf: literal run overflows");
      std::memcpy(out.data() + op, in + ip, len);
      ip += len;
      op += len;
    } else {  // back reference
      std::size_t len = ctrl >> 5;
      if (len == 7) {
        if (ip >= in_size) throw std::runtime_error("lzf: truncated length");
        len += in[ip++];
      }
      if (ip >= in_size) throw std::runtime_error("lzf: truncated reference");
      const std::size_t back = ((ctrl & 0x1f) << 8) + in[ip++] + 1;
      len += 2;
      if (back > op || op + len > out_size) throw std::runtime_error("lzf: reference out of range");
      for (std::size_t k = 0; k < len; ++k, ++op) out[op] = out[op - back];  // may overlap
    }
  }
  if (op != out_size) throw std::runtime_error("lzf: decompressed size mismatch");
  return out;
}

namespace {
PointCloudData read_ply_file(const std::filesystem::path& path) {
  const std::vector<std::uint8_t> bytes = slurp(path);
  std::size_t pos = 0;
  auto line = [&]() {
    const std::size_t start = pos;
    while (pos < bytes.size() && bytes[pos] != '\n') ++pos;
    if (pos >= bytes.size()) fail(path, "truncated header");
    std::string s(bytes.begin() + start, bytes.begin() + pos);
    ++pos;
    if (!s.empty() && s.back() == '\r') s.pop_back();
    return s;
  };
  if (line() != "ply") fail(path, "not a PLY file");
  std::string format;
  struct Element {
    std::string name;
    std::size_t count = 0;
    std::vector<Field> fields;
  };
  std::vector<Element> elements;
  for (;;) {
    std::istringstream ls(line());
    std::string kw;
    ls >> kw;
    if (kw == "end_header") break;
    if (kw == "format") ls >> format;
    else if (kw == "element") {
      Element e;
      std::string count;
      ls >> e.name >> count;
      e.count = static_cast<std::size_t>(header_int(path, "element " + e.name + " count", count, 0, 1LL << 40));
      elements.push_back(e);
    } else if (kw == "property") {
      if (elements.empty()) fail(path, "property before element");
      Field f;
      std::string t;
      ls >> t;
      if (t == "list") {
        std::string ct, it;
        ls >> ct >> it >> f.name;
        if (!ply_type(ct, &f.list_count) || !ply_type(it, &f.type)) fail(path, "bad list property types");
        f.list = true;
      } else {
        if (!ply_type(t, &f.type)) fail(path, "unknown property type '" + t + "'");
        ls >> f.name;
        f.role = role_of(f.name);
      }
      elements.back().fields.push_back(f);
    }
  }
  const bool ascii = format == "ascii", big = format == "binary_big_endian";
  if (!ascii && !big && format != "binary_little_endian") fail(path, "unknown format '" + format + "'");
  PointCloudData c;
  std::istringstream text;
  if (ascii) text.str(std::string(bytes.begin() + pos, bytes.end()));
  for (const Element& e : elements) {
    const bool vertex = e.name == "vertex";
    if (vertex) {
      bool color = false, label = false, prob = false;
      finish_fields(e.fields, path, &color, &label, &prob);
      std::size_t each = 0;  // bytes per vertex at least: a binary value is its size, an ascii one a digit and a space
      for (const Field& f : e.fields) each += ascii ? 2 : (f.list ? f.list_count.size : f.type.size);
      check_fits(path, e.count, each, bytes.size() - pos + (ascii ? 1 : 0), "vertex element");
      allocate(c, e.count, color, label, prob);
      c.width = static_cast<int>(e.count);
    }
    for (std::size_t i = 0; i < e.count; ++i)
      for (const Field& f : e.fields) {
        std::size_t n = 1;
        if (f.list) {
          if (ascii) {
            double v;
            if (!(text >> v)) fail(path, "truncated data in element " + e.name);
            n = static_cast<std::size_t>(v);
          } else {
            if (pos + f.list_count.size > bytes.size()) fail(path, "truncated data in element " + e.name);
            n = static_cast<std::size_t>(decode(bytes.data() + pos, f.list_count, big));
            pos += f.list_count.size;
          }
        }
        for (std::size_t k = 0; k < n; ++k) {
          double v = 0;
          std::uint8_t raw[8] = {};
          if (ascii) {
            if (!(text >> v)) fail(path, "truncated data in element " + e.name);
            if (f.role == kPackedRgb) {
              const auto u = static_cast<std::uint32_t>(v);
              std::memcpy(raw, &u, 4);
            }
          } else {
            if (pos + f.type.size > bytes.size()) fail(path, "truncated data in element " + e.name);
            v = decode(bytes.data() + pos, f.type, big);
            std::memcpy(raw, bytes.data() + pos, f.type.size);
            if (big) std::reverse(raw, raw + f.type.size);
            pos += f.type.size;
          }
          if (vertex && !f.list) store(c, i, f, v, raw);
        }
      }
    if (vertex) break;  // later elements (faces) are not needed
  }
  if (c.points.empty() && std::none_of(elements.begin(), elements.end(), [](const Element& e) { return e.name == "vertex"; }))
    fail(path, "no vertex element");
  return c;
}

PointCloudData read_pcd_file(const std::filesystem::path& path) {
  const std::vector<std::uint8_t> bytes = slurp(path);
  std::size_t pos = 0;
  std::vector<Field> fields;
  std::size_t points = 0;
  int width = 0, height = 1;
  std::string data;
  std::vector<std::string> sizes, types, counts;
  while (data.empty()) {
    const std::size_t start = pos;
    while (pos < bytes.size() && bytes[pos] != '\n') ++pos;
    if (pos >= bytes.size()) fail(path, "truncated header");
    std::string s(bytes.begin() + start, bytes.begin() + pos);
    ++pos;
    if (s.empty() || s[0] == '#') continue;
    std::istringstream ls(s);
    std::string kw, tok;
    ls >> kw;
    std::vector<std::string> rest;
    while (ls >> tok) rest.push_back(tok);
    if (kw == "FIELDS") {
      for (const auto& n : rest) {
        Field f;
        f.name = n;
        f.role = role_of(n);
        fields.push_back(f);
      }
    } else if (kw == "SIZE") sizes = rest;
    else if (kw == "TYPE") types = rest;
    else if (kw == "COUNT") counts = rest;
    else if (kw == "WIDTH" && !rest.empty()) width = static_cast<int>(header_int(path, "WIDTH", rest[0], 0, 1 << 30));
    else if (kw == "HEIGHT" && !rest.empty()) height = static_cast<int>(header_int(path, "HEIGHT", rest[0], 1, 1 << 30));
    else if (kw == "POINTS" && !rest.empty()) points = static_cast<std::size_t>(header_int(path, "POINTS", rest[0], 0, 1LL << 40));
    else if (kw == "DATA" && !rest.empty()) data = rest[0];
  }
  if (fields.empty() || sizes.size() != fields.size() || types.size() != fields.size())
    fail(path, "FIELDS/SIZE/TYPE disagree");
  std::size_t record = 0;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    fields[i].type = {static_cast<int>(header_int(path, "SIZE of " + fields[i].name, sizes[i], 1, 8)),
                      static_cast<char>(std::tolower(types[i][0]))};
    fields[i].count = counts.size() == fields.size() ? static_cast<int>(header_int(path, "COUNT of " + fields[i].name, counts[i], 1, 1 << 16)) : 1;
    if (fields[i].type.size != 1 && fields[i].type.size != 2 && fields[i].type.size != 4 && fields[i].type.size != 8)
      fail(path, "bad field size");
    fields[i].offset = record;
    record += static_cast<std::size_t>(fields[i].type.size) * fields[i].count;
  }
  if (points == 0) points = static_cast<std::size_t>(width) * height;
  bool color = false, label = false, prob = false;
  finish_fields(fields, path, &color, &label, &prob);
  std::size_t ascii_each = 0;  // a digit and a space per value at least
  for (const Field& f : fields) ascii_each += 2 * static_cast<std::size_t>(f.count);
  const std::size_t data_bytes = bytes.size() - pos;
  if (data == "ascii") check_fits(path, points, ascii_each, data_bytes + 1, "ascii data");
  else if (data == "binary") check_fits(path, points, record, data_bytes, "binary data");
  else if (data == "binary_compressed")  // LZF expands at most 88× (a 3-byte back reference copies ≤ 264 bytes)
    check_fits(path, points, record, 88 * data_bytes, "compressed data");
  PointCloudData c;
  allocate(c, points, color, label, prob);
  c.width = width;
  c.height = height;
  if (data == "ascii") {
    std::istringstream text(std::string(bytes.begin() + pos, bytes.end()));
    for (std::size_t i = 0; i < points; ++i)
      for (const Field& f : fields)
        for (int k = 0; k < f.count; ++k) {
          std::string tok;
          if (!(text >> tok)) fail(path, "truncated ascii data at point " + std::to_string(i));
          const double v = tok == "nan" || tok == "NaN" ? NAN : std::stod(tok);
          std::uint8_t raw[8] = {};
          if (f.role == kPackedRgb) {  // ascii rgb is the float or integer whose bits pack the colour
            if (f.type.kind == 'f') {
              const float fv = static_cast<float>(v);
              std::memcpy(raw, &fv, 4);
            } else {
              const auto u = static_cast<std::uint32_t>(v);
              std::memcpy(raw, &u, 4);
            }
          }
          if (k == 0) store(c, i, f, v, raw);
        }
  } else if (data == "binary") {
    if (pos + record * points > bytes.size()) fail(path, "truncated binary data");
    for (std::size_t i = 0; i < points; ++i)
      for (const Field& f : fields) {
        const std::uint8_t* p = bytes.data() + pos + i * record + f.offset;
        store(c, i, f, decode(p, f.type, false), p);
      }
  } else if (data == "binary_compressed") {
    if (pos + 8 > bytes.size()) fail(path, "truncated compressed header");
    std::uint32_t csize, usize;
    std::memcpy(&csize, bytes.data() + pos, 4);
    std::memcpy(&usize, bytes.data() + pos + 4, 4);
    pos += 8;
    if (pos + csize > bytes.size()) fail(path, "truncated compressed data");
    if (usize != record * points) fail(path, "compressed size does not match the fields");
    std::vector<std::uint8_t> raw;
    try {
      raw = lzf_decompress(bytes.data() + pos, csize, usize);
    } catch (const std::exception& e) {
      fail(path, e.what());
    }
    // Field-major after decompression: all values of field 0, then field 1, …
    std::size_t base = 0;
    for (const Field& f : fields) {
      const std::size_t stride = static_cast<std::size_t>(f.type.size) * f.count;
      for (std::size_t i = 0; i < points; ++i) {
        const std::uint8_t* p = raw.data() + base + i * stride;
        store(c, i, f, decode(p, f.type, false), p);
      }
      base += stride * points;
    }
  } else {
    fail(path, "unknown DATA '" + data + "'");
  }
  return c;
}

// The file name on every error: a library exception from a bad value (std::stod's "stod", an
// allocation) says what and where.
template <typename Read>
PointCloudData with_file_name(const std::filesystem::path& path, Read read) {
  try {
    return read(path);
  } catch (const std::bad_alloc&) {
    fail(path, "too large to load into memory");
  } catch (const std::logic_error& e) {  // invalid_argument, out_of_range, length_error
    fail(path, std::string("malformed value (") + e.what() + ")");
  }
}
}  // namespace

PointCloudData read_ply(const std::filesystem::path& path) { return with_file_name(path, read_ply_file); }
PointCloudData read_pcd(const std::filesystem::path& path) { return with_file_name(path, read_pcd_file); }

PointCloudData read_point_cloud(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char ch) { return std::tolower(ch); });
  if (ext == ".ply") return read_ply(path);
  if (ext == ".pcd") return read_pcd(path);
  fail(path, "unknown point cloud extension (want .ply or .pcd)");
}

}  // namespace edgescene::eval
