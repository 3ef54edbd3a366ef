#include "eval/datasets/pose2sim_result.hpp"

#include <algorithm>
#include <utility>

namespace edgescene::eval {

std::vector<Person3D> pose2sim_trc_persons(const TrcData& trc) {
  static const std::pair<const char*, int> kMarkers[] = {
      {"RHip", kRHip},     {"RKnee", kRKnee},   {"RAnkle", kRAnkle},       {"LHip", kLHip},
      {"LKnee", kLKnee},   {"LAnkle", kLAnkle}, {"Nose", kNose},           {"RShoulder", kRShoulder},
      {"RElbow", kRElbow}, {"RWrist", kRWrist}, {"LShoulder", kLShoulder}, {"LElbow", kLElbow},
      {"LWrist", kLWrist}};
  const double scale = trc.units == "mm" ? 1e-3 : trc.units == "cm" ? 1e-2 : 1.0;
  std::vector<std::pair<int, int>> map;  // (marker index, joint)
  for (auto [name, joint] : kMarkers)
    if (const int i = trc.marker_index(name); i >= 0) map.emplace_back(i, joint);
  std::vector<Person3D> out;
  out.reserve(trc.frames.size());
  for (const TrcFrame& f : trc.frames) {
    Person3D p;
    for (auto [i, joint] : map) {
      const Eigen::Vector3d& m = f.markers[static_cast<std::size_t>(i)];
      if (!m.allFinite()) continue;
      p.joints[joint].pos = scale * Eigen::Vector3d(m.z(), m.x(), m.y());
      p.joints[joint].conf = 1;
    }
    out.push_back(p);
  }
  return out;
}

std::vector<std::filesystem::path> list_trc_files(const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> out;
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return out;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec))
    if (e.is_regular_file() && e.path().extension() == ".trc") out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace edgescene::eval
