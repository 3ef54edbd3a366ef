#include "eval/datasets/pointcloud_io.hpp"
#include "eval/datasets/pointcloud_fields.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace edgescene::eval {

using namespace pointcloud_detail;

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

struct PlyElement {
  std::string name;
  std::size_t count = 0;
  std::vector<Field> fields;
};

struct PlyHeader {
  std::vector<PlyElement> elements;
  bool ascii = false, big_endian = false;
  std::size_t body = 0;  ///< offset of the first byte after end_header
};

PlyHeader read_ply_header(const std::vector<std::uint8_t>& bytes, const std::filesystem::path& path) {
  PlyHeader h;
  std::size_t pos = 0;
  if (next_header_line(bytes, pos, path) != "ply") fail(path, "not a PLY file");
  std::string format;
  for (;;) {
    std::istringstream ls(next_header_line(bytes, pos, path));
    std::string kw;
    ls >> kw;
    if (kw == "end_header") break;
    if (kw == "format")
      ls >> format;
    else if (kw == "element") {
      PlyElement e;
      std::string count;
      ls >> e.name >> count;
      e.count = static_cast<std::size_t>(header_int(path, "element " + e.name + " count", count, 0, 1LL << 40));
      h.elements.push_back(e);
    } else if (kw == "property") {
      if (h.elements.empty()) fail(path, "property before element");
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
      h.elements.back().fields.push_back(f);
    }
  }
  h.ascii = format == "ascii";
  h.big_endian = format == "binary_big_endian";
  if (!h.ascii && !h.big_endian && format != "binary_little_endian") fail(path, "unknown format '" + format + "'");
  h.body = pos;
  return h;
}

// The values of a PLY body in file order, ascii or binary.
class PlyBodyReader {
 public:
  PlyBodyReader(const std::vector<std::uint8_t>& bytes, const PlyHeader& header, const std::filesystem::path& path)
      : bytes_(bytes), path_(path), ascii_(header.ascii), big_(header.big_endian), pos_(header.body) {
    if (ascii_) text_.str(std::string(bytes.begin() + pos_, bytes.end()));
  }
  std::size_t pos() const { return pos_; }

  // The length of list property f.
  std::size_t list_length(const Field& f, const std::string& element) {
    if (ascii_) {
      double v;
      if (!(text_ >> v)) fail(path_, "truncated data in element " + element);
      return pointcloud_detail::list_length(v, path_, element);
    }
    if (pos_ + f.list_count.size > bytes_.size()) fail(path_, "truncated data in element " + element);
    const std::size_t n =
        pointcloud_detail::list_length(decode(bytes_.data() + pos_, f.list_count, big_), path_, element);
    pos_ += f.list_count.size;
    return n;
  }

  // One value of f; raw receives its bytes in host order (a packed colour is read from them).
  double value(const Field& f, const std::string& element, std::uint8_t raw[8]) {
    double v = 0;
    if (ascii_) {
      if (!(text_ >> v)) fail(path_, "truncated data in element " + element);
      if (f.role == kPackedRgb) {
        const std::uint32_t u = packed_colour_bits(v, path_);
        std::memcpy(raw, &u, 4);
      }
      return v;
    }
    if (pos_ + f.type.size > bytes_.size()) fail(path_, "truncated data in element " + element);
    v = decode(bytes_.data() + pos_, f.type, big_);
    std::memcpy(raw, bytes_.data() + pos_, f.type.size);
    if (big_) std::reverse(raw, raw + f.type.size);
    pos_ += f.type.size;
    return v;
  }

 private:
  const std::vector<std::uint8_t>& bytes_;
  const std::filesystem::path& path_;
  const bool ascii_, big_;
  std::size_t pos_;
  std::istringstream text_;
};

// Sizes the cloud for the vertex element, once its count is known to fit the bytes left.
void allocate_vertices(PointCloudData& c, const PlyElement& e, bool ascii, std::size_t bytes_left,
                       const std::filesystem::path& path) {
  bool color = false, label = false, prob = false;
  finish_fields(e.fields, path, &color, &label, &prob);
  std::size_t each = 0;  // bytes per vertex at least: a binary value is its size, an ascii one a digit and a space
  for (const Field& f : e.fields) each += ascii ? 2 : (f.list ? f.list_count.size : f.type.size);
  check_fits(path, e.count, each, bytes_left + (ascii ? 1 : 0), "vertex element");
  allocate(c, e.count, color, label, prob);
  c.width = static_cast<int>(e.count);
}

// Reads (or, with vertices == nullptr, skips) every item of element e.
void read_ply_element(PlyBodyReader& body, const PlyElement& e, PointCloudData* vertices) {
  for (std::size_t i = 0; i < e.count; ++i)
    for (const Field& f : e.fields) {
      const std::size_t n = f.list ? body.list_length(f, e.name) : 1;
      for (std::size_t k = 0; k < n; ++k) {
        std::uint8_t raw[8] = {};
        const double v = body.value(f, e.name, raw);
        if (vertices && !f.list) store(*vertices, i, f, v, raw);
      }
    }
}

PointCloudData read_ply_file(const std::filesystem::path& path) {
  const std::vector<std::uint8_t> bytes = slurp(path);
  const PlyHeader header = read_ply_header(bytes, path);
  PointCloudData c;
  PlyBodyReader body(bytes, header, path);
  for (const PlyElement& e : header.elements) {
    const bool vertex = e.name == "vertex";
    if (vertex) allocate_vertices(c, e, header.ascii, bytes.size() - body.pos(), path);
    read_ply_element(body, e, vertex ? &c : nullptr);
    if (vertex) break;  // later elements (faces) are not needed
  }
  if (c.points.empty() && std::none_of(header.elements.begin(), header.elements.end(),
                                       [](const PlyElement& e) { return e.name == "vertex"; }))
    fail(path, "no vertex element");
  return c;
}

struct PcdHeader {
  std::vector<Field> fields;  ///< with type, count and offset in a binary record
  std::size_t record = 0;     ///< bytes per point in binary data
  std::size_t points = 0;     ///< POINTS, or WIDTH × HEIGHT when absent
  int width = 0, height = 1;
  std::string data;      ///< DATA: ascii, binary or binary_compressed
  std::size_t body = 0;  ///< offset of the first byte after the DATA line
};

// The header's lines up to DATA; SIZE, TYPE and COUNT stay text until every line is read.
struct PcdHeaderLines {
  std::vector<std::string> sizes, types, counts;
};
PcdHeaderLines read_pcd_header_lines(const std::vector<std::uint8_t>& bytes, const std::filesystem::path& path,
                                     PcdHeader& h) {
  PcdHeaderLines lines;
  std::size_t pos = 0;
  while (h.data.empty()) {
    const std::string s = next_header_line(bytes, pos, path);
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
        h.fields.push_back(f);
      }
    } else if (kw == "SIZE")
      lines.sizes = rest;
    else if (kw == "TYPE")
      lines.types = rest;
    else if (kw == "COUNT")
      lines.counts = rest;
    else if (kw == "WIDTH" && !rest.empty())
      h.width = static_cast<int>(header_int(path, "WIDTH", rest[0], 0, 1 << 30));
    else if (kw == "HEIGHT" && !rest.empty())
      h.height = static_cast<int>(header_int(path, "HEIGHT", rest[0], 1, 1 << 30));
    else if (kw == "POINTS" && !rest.empty())
      h.points = static_cast<std::size_t>(header_int(path, "POINTS", rest[0], 0, 1LL << 40));
    else if (kw == "DATA" && !rest.empty())
      h.data = rest[0];
  }
  h.body = pos;
  return lines;
}

PcdHeader read_pcd_header(const std::vector<std::uint8_t>& bytes, const std::filesystem::path& path) {
  PcdHeader h;
  const PcdHeaderLines lines = read_pcd_header_lines(bytes, path, h);
  std::vector<Field>& fields = h.fields;
  if (fields.empty() || lines.sizes.size() != fields.size() || lines.types.size() != fields.size())
    fail(path, "FIELDS/SIZE/TYPE disagree");
  for (std::size_t i = 0; i < fields.size(); ++i) {
    fields[i].type = {static_cast<int>(header_int(path, "SIZE of " + fields[i].name, lines.sizes[i], 1, 8)),
                      static_cast<char>(std::tolower(lines.types[i][0]))};
    fields[i].count =
        lines.counts.size() == fields.size()
            ? static_cast<int>(header_int(path, "COUNT of " + fields[i].name, lines.counts[i], 1, 1 << 16))
            : 1;
    if (fields[i].type.size != 1 && fields[i].type.size != 2 && fields[i].type.size != 4 && fields[i].type.size != 8)
      fail(path, "bad field size");
    fields[i].offset = h.record;
    h.record += static_cast<std::size_t>(fields[i].type.size) * fields[i].count;
  }
  if (h.points == 0) h.points = static_cast<std::size_t>(h.width) * h.height;
  return h;
}

// The point count must fit the bytes after the header before anything is allocated.
void check_pcd_fits(const PcdHeader& h, std::size_t data_bytes, const std::filesystem::path& path) {
  std::size_t ascii_each = 0;  // a digit and a space per value at least
  for (const Field& f : h.fields) ascii_each += 2 * static_cast<std::size_t>(f.count);
  if (h.data == "ascii")
    check_fits(path, h.points, ascii_each, data_bytes + 1, "ascii data");
  else if (h.data == "binary")
    check_fits(path, h.points, h.record, data_bytes, "binary data");
  else if (h.data == "binary_compressed")  // LZF expands at most 88× (a 3-byte back reference copies ≤ 264 bytes)
    check_fits(path, h.points, h.record, 88 * data_bytes, "compressed data");
}

void read_pcd_ascii(const std::vector<std::uint8_t>& bytes, const PcdHeader& h, const std::filesystem::path& path,
                    PointCloudData& c) {
  std::istringstream text(std::string(bytes.begin() + h.body, bytes.end()));
  for (std::size_t i = 0; i < h.points; ++i)
    for (const Field& f : h.fields)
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
            const std::uint32_t u = packed_colour_bits(v, path);
            std::memcpy(raw, &u, 4);
          }
        }
        if (k == 0) store(c, i, f, v, raw);
      }
}

void read_pcd_binary(const std::vector<std::uint8_t>& bytes, const PcdHeader& h, const std::filesystem::path& path,
                     PointCloudData& c) {
  if (h.body + h.record * h.points > bytes.size()) fail(path, "truncated binary data");
  for (std::size_t i = 0; i < h.points; ++i)
    for (const Field& f : h.fields) {
      const std::uint8_t* p = bytes.data() + h.body + i * h.record + f.offset;
      store(c, i, f, decode(p, f.type, false), p);
    }
}

void read_pcd_compressed(const std::vector<std::uint8_t>& bytes, const PcdHeader& h, const std::filesystem::path& path,
                         PointCloudData& c) {
  std::size_t pos = h.body;
  if (pos + 8 > bytes.size()) fail(path, "truncated compressed header");
  std::uint32_t csize, usize;
  std::memcpy(&csize, bytes.data() + pos, 4);
  std::memcpy(&usize, bytes.data() + pos + 4, 4);
  pos += 8;
  if (pos + csize > bytes.size()) fail(path, "truncated compressed data");
  if (usize != h.record * h.points) fail(path, "compressed size does not match the fields");
  std::vector<std::uint8_t> raw;
  try {
    raw = lzf_decompress(bytes.data() + pos, csize, usize);
  } catch (const std::exception& e) {
    fail(path, e.what());
  }
  // Field-major after decompression: all values of field 0, then field 1, …
  std::size_t base = 0;
  for (const Field& f : h.fields) {
    const std::size_t stride = static_cast<std::size_t>(f.type.size) * f.count;
    for (std::size_t i = 0; i < h.points; ++i) {
      const std::uint8_t* p = raw.data() + base + i * stride;
      store(c, i, f, decode(p, f.type, false), p);
    }
    base += stride * h.points;
  }
}

PointCloudData read_pcd_file(const std::filesystem::path& path) {
  const std::vector<std::uint8_t> bytes = slurp(path);
  const PcdHeader h = read_pcd_header(bytes, path);
  bool color = false, label = false, prob = false;
  finish_fields(h.fields, path, &color, &label, &prob);
  check_pcd_fits(h, bytes.size() - h.body, path);
  PointCloudData c;
  allocate(c, h.points, color, label, prob);
  c.width = h.width;
  c.height = h.height;
  if (h.data == "ascii")
    read_pcd_ascii(bytes, h, path, c);
  else if (h.data == "binary")
    read_pcd_binary(bytes, h, path, c);
  else if (h.data == "binary_compressed")
    read_pcd_compressed(bytes, h, path, c);
  else
    fail(path, "unknown DATA '" + h.data + "'");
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
