#include "runtime/video_matching.hpp"

#include <algorithm>
#include <cctype>
#include <map>
#include <stdexcept>

#include "io/video_reader.hpp"

namespace edgescene::runtime {

namespace fs = std::filesystem;

namespace {

bool digit(char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; }

/// The number starting at s[i] without its leading zeros ("0" for zeros only); i moves past it.
std::string number_at(const std::string& s, std::size_t& i) {
  const std::size_t start = i;
  while (i < s.size() && digit(s[i])) ++i;
  const std::string n = s.substr(start, i - start);
  const std::size_t z = n.find_first_not_of('0');
  return z == std::string::npos ? "0" : n.substr(z);
}

/// Natural order: digit runs compare as numbers (cam2 < cam10), the rest character by character.
bool natural_less(const std::string& a, const std::string& b) {
  std::size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (digit(a[i]) && digit(b[j])) {
      const std::string na = number_at(a, i), nb = number_at(b, j);
      if (na != nb) return na.size() != nb.size() ? na.size() < nb.size() : na < nb;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i, ++j;
    }
  }
  return a.size() - i < b.size() - j || (a.size() - i == b.size() - j && a < b);
}

}  // namespace

std::string camera_name_key(const std::string& name) {
  std::string out;
  for (std::size_t i = 0; i < name.size();) {
    const unsigned char c = static_cast<unsigned char>(name[i]);
    if (digit(name[i])) {
      out += number_at(name, i);
      continue;
    }
    if (std::isalpha(c)) out += static_cast<char>(std::tolower(c));
    ++i;
  }
  return out;
}

std::vector<fs::path> list_videos(const std::vector<std::string>& args) {
  std::vector<fs::path> out;
  for (const std::string& a : args) {
    const fs::path p(a);
    std::error_code ec;
    if (fs::is_directory(p, ec)) {
      std::vector<fs::path> found;
      for (const auto& e : fs::directory_iterator(p))
        if (e.is_regular_file() && io::is_video_file(e.path())) found.push_back(e.path());
      if (found.empty())
        throw std::runtime_error(a + ": no video files (.mp4 .avi .mov .mkv .webm .m4v .mpg) in the folder");
      std::sort(found.begin(), found.end(), [](const fs::path& x, const fs::path& y) {
        return natural_less(x.filename().string(), y.filename().string());
      });
      out.insert(out.end(), found.begin(), found.end());
    } else if (fs::exists(p, ec)) {
      out.push_back(p);
    } else {
      throw std::runtime_error(a + ": cannot open video (missing)");
    }
  }
  return out;
}

VideoMatch match_videos(const Rig& rig, const std::vector<fs::path>& videos) {
  std::map<std::string, int> camera_of_key;
  for (std::size_t c = 0; c < rig.size(); ++c) camera_of_key[camera_name_key(rig.cameras[c].id)] = static_cast<int>(c);
  std::vector<int> camera_of_video(videos.size(), -1);
  std::size_t named = 0;
  for (std::size_t v = 0; v < videos.size(); ++v)
    if (const auto it = camera_of_key.find(camera_name_key(videos[v].stem().string())); it != camera_of_key.end())
      camera_of_video[v] = it->second, ++named;
  std::string ids;
  for (const Camera& c : rig.cameras) ids += (ids.empty() ? "" : ", ") + c.id;
  VideoMatch m;
  if (named == 0) {
    if (videos.size() != rig.size())
      throw std::runtime_error(std::to_string(videos.size()) + " videos, none named after a camera, for " +
                               std::to_string(rig.size()) + " calibrated cameras (" + ids +
                               "): name the videos after the cameras");
    m.warnings.push_back("no video is named after a camera (" + ids + "): matched by order");
    for (std::size_t v = 0; v < videos.size(); ++v) camera_of_video[v] = static_cast<int>(v);
  }
  std::vector<int> video_of_camera(rig.size(), -1);
  for (std::size_t v = 0; v < videos.size(); ++v) {
    const int c = camera_of_video[v];
    if (c < 0)
      throw std::runtime_error(videos[v].string() + ": the calibration has no camera '" + videos[v].stem().string() +
                               "' (cameras: " + ids + ")");
    if (video_of_camera[c] >= 0)
      throw std::runtime_error("two videos for camera '" + rig.cameras[c].id +
                               "': " + videos[video_of_camera[c]].string() + " and " + videos[v].string());
    video_of_camera[c] = static_cast<int>(v);
  }
  for (std::size_t c = 0; c < rig.size(); ++c) {
    if (video_of_camera[c] < 0) {
      m.warnings.push_back("camera '" + rig.cameras[c].id + "' has no video: running without it");
      continue;
    }
    m.rig.cameras.push_back(rig.cameras[c]);
    m.videos.push_back(videos[video_of_camera[c]]);
  }
  if (m.rig.size() < 2)
    throw std::runtime_error("only " + std::to_string(m.rig.size()) + " camera with a video: 3D needs at least two");
  return m;
}

}  // namespace edgescene::runtime
