#include "eval/datasets/trc_reader.hpp"

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace edgescene::eval {

namespace {

std::vector<std::string> split_tabs(const std::string& line) {
  std::vector<std::string> out;
  std::string field;
  for (char c : line) {
    if (c == '\t') {
      out.push_back(field);
      field.clear();
    } else if (c != '\r' && c != '\n') {
      field += c;
    }
  }
  out.push_back(field);
  return out;
}

[[noreturn]] void fail(const std::string& name, int line, const std::string& what) {
  throw std::runtime_error(name + ":" + std::to_string(line) + ": " + what);
}

// A field's number; NaN for an empty field or "nan" (a marker the frame lacks). ±inf is no value a
// file could mean: an error, like text.
double to_number(const std::string& s, const std::string& name, int line) {
  if (s.empty()) return std::numeric_limits<double>::quiet_NaN();
  double v = 0;
  try {
    std::size_t used = 0;
    v = std::stod(s, &used);
    if (used != s.size()) throw std::invalid_argument(s);
  } catch (const std::exception&) {
    fail(name, line, "not a number: '" + s + "'");
  }
  if (std::isinf(v)) fail(name, line, "not a finite number: '" + s + "'");
  return v;
}

// Frame# is a whole number ≥ 0 that fits an int (a NaN or 1e300 cast to int is undefined).
int frame_number(const std::string& s, const std::string& name, int line) {
  const double v = to_number(s, name, line);
  if (!(v >= 0 && v <= std::numeric_limits<int>::max() && v == std::floor(v)))
    fail(name, line, "Frame# must be a whole number >= 0: '" + s + "'");
  return static_cast<int>(v);
}

}  // namespace

int TrcData::marker_index(const std::string& n) const {
  for (std::size_t i = 0; i < marker_names.size(); ++i)
    if (marker_names[i] == n) return static_cast<int>(i);
  return -1;
}

TrcData parse_trc(const std::string& text, const std::string& name) {
  std::istringstream in(text);
  std::vector<std::string> header(5);
  for (int i = 0; i < 5; ++i)
    if (!std::getline(in, header[i]))
      throw std::runtime_error(name + ": TRC header ends before line " + std::to_string(i + 1));
  if (header[0].rfind("PathFileType", 0) != 0)
    throw std::runtime_error(name + ": not a TRC file (no PathFileType line)");
  const auto keys = split_tabs(header[1]), values = split_tabs(header[2]);
  TrcData d;
  for (std::size_t i = 0; i < keys.size() && i < values.size(); ++i) {
    if (keys[i] == "DataRate") d.data_rate = to_number(values[i], name, 3);
    if (keys[i] == "Units") d.units = values[i];
  }
  const auto names = split_tabs(header[3]);
  if (names.size() < 3 || names[0] != "Frame#")
    throw std::runtime_error(name + ":4: expected 'Frame#' and marker names");
  for (std::size_t i = 2; i < names.size(); ++i)
    if (!names[i].empty()) d.marker_names.push_back(names[i]);
  const std::size_t m = d.marker_names.size();
  std::string line;
  for (int ln = 6; std::getline(in, line); ++ln) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const auto f = split_tabs(line);
    if (f.size() < 2) fail(name, ln, "too few fields");
    TrcFrame fr;
    fr.frame = frame_number(f[0], name, ln);
    fr.time = to_number(f[1], name, ln);
    if (std::isnan(fr.time)) fail(name, ln, "no time");
    fr.markers.assign(m, Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN()));
    for (std::size_t k = 0; k < m; ++k)
      for (int a = 0; a < 3; ++a) {
        const std::size_t i = 2 + 3 * k + static_cast<std::size_t>(a);
        if (i < f.size()) fr.markers[k][a] = to_number(f[i], name, ln);
      }
    d.frames.push_back(std::move(fr));
  }
  return d;
}

TrcData read_trc(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot read " + file.string());
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_trc(ss.str(), file.string());
}

}  // namespace edgescene::eval
