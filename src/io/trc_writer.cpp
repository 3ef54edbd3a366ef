#include "io/trc_writer.hpp"

#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace edgescene::io {

namespace {
std::string number(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}
}  // namespace

Eigen::Vector3d to_trc_axes(const Eigen::Vector3d& p, bool y_up) {
  return y_up ? Eigen::Vector3d(p.y(), p.z(), p.x()) : p;
}
Eigen::Vector3d from_trc_axes(const Eigen::Vector3d& p, bool y_up) {
  return y_up ? Eigen::Vector3d(p.z(), p.x(), p.y()) : p;
}

std::string trc_text(const std::string& file_name, const std::vector<std::string>& names,
                     const std::vector<TrcRow>& rows, const TrcOptions& o) {
  std::ostringstream s;
  const std::string rate = number(o.data_rate, 6);
  const long first = rows.empty() ? 1 : rows.front().frame;
  s << "PathFileType\t4\t(X/Y/Z)\t" << file_name << "\n";
  s << "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n";
  s << rate << "\t" << rate << "\t" << rows.size() << "\t" << names.size() << "\t" << o.units << "\t" << rate << "\t"
    << first << "\t" << rows.size() << "\n";
  s << "Frame#\tTime";
  for (const std::string& n : names) s << "\t" << n << "\t\t";
  s << "\n\t";
  for (std::size_t i = 0; i < names.size(); ++i) s << "\tX" << i + 1 << "\tY" << i + 1 << "\tZ" << i + 1;
  s << "\n";
  for (const TrcRow& r : rows) {
    if (r.markers.size() != names.size())
      throw std::invalid_argument("trc_text: frame " + std::to_string(r.frame) + " has " +
                                  std::to_string(r.markers.size()) + " markers, the header " +
                                  std::to_string(names.size()));
    s << r.frame << "\t" << number(r.time_s, 6);
    for (const auto& m : r.markers) {
      if (!m) {
        s << "\t\t\t";
        continue;
      }
      const Eigen::Vector3d p = to_trc_axes(*m, o.y_up);
      s << "\t" << number(p.x(), o.decimals) << "\t" << number(p.y(), o.decimals) << "\t" << number(p.z(), o.decimals);
    }
    s << "\n";
  }
  return s.str();
}

void write_trc(const std::filesystem::path& path, const std::vector<std::string>& names,
               const std::vector<TrcRow>& rows, const TrcOptions& options) {
  const std::string text = trc_text(path.filename().string(), names, rows, options);
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) throw std::runtime_error(path.string() + ": cannot open for writing");
  f << text;
  if (!f.flush()) throw std::runtime_error(path.string() + ": write failed");
}

}  // namespace edgescene::io
