#pragma once
// A minimal TRC reader for the tests: the header's key/value line and the rows, with empty cells kept.
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace edgescene::test {

struct ParsedTrc {
  std::vector<std::string> header_lines;    ///< the five header lines
  std::map<std::string, std::string> meta;  ///< DataRate … OrigNumFrames → value
  std::vector<std::string> markers;
  std::vector<std::vector<std::optional<double>>> rows;  ///< Frame#, Time, then X Y Z per marker
};

inline std::vector<std::string> split_tabs(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream s(line);
  while (std::getline(s, cell, '\t')) out.push_back(cell);
  if (!line.empty() && line.back() == '\t') out.push_back("");
  return out;
}

inline ParsedTrc parse_trc(const std::string& path) {
  ParsedTrc t;
  std::ifstream f(path);
  std::string line;
  for (int i = 0; i < 5 && std::getline(f, line); ++i) t.header_lines.push_back(line);
  if (t.header_lines.size() < 5) return t;
  const auto keys = split_tabs(t.header_lines[1]), values = split_tabs(t.header_lines[2]);
  for (std::size_t i = 0; i < keys.size() && i < values.size(); ++i) t.meta[keys[i]] = values[i];
  const auto names = split_tabs(t.header_lines[3]);
  for (std::size_t i = 2; i < names.size(); i += 3) t.markers.push_back(names[i]);
  while (std::getline(f, line)) {
    std::vector<std::optional<double>> row;
    for (const std::string& c : split_tabs(line))
      row.push_back(c.empty() ? std::nullopt : std::optional<double>(std::stod(c)));
    t.rows.push_back(row);
  }
  return t;
}

}  // namespace edgescene::test
