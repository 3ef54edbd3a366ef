#include "eval/datasets/openpose_json.hpp"

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "core/skeleton.hpp"

namespace edgescene::eval {

namespace {

[[noreturn]] void fail(const std::string& name, const std::string& what) {
  throw std::runtime_error("OpenPose JSON " + name + ": " + what);
}

}  // namespace

std::vector<Person2D> parse_openpose_json(const std::string& text, const std::string& name,
                                          const OpenPoseOptions& options) {
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    fail(name, std::string("invalid JSON: ") + e.what());
  }
  if (!doc.is_object() || !doc.contains("people") || !doc["people"].is_array()) fail(name, "no 'people' list");
  const auto& map = options.format == OpenPoseFormat::kBody25 ? body25_to_joint() : body25b_to_joint();
  std::vector<Person2D> out;
  int index = 0;
  for (const auto& person : doc["people"]) {
    const std::string who = "person " + std::to_string(index++);
    if (!person.is_object()) fail(name, who + " is not an object");
    Person2D p;
    if (person.contains("pose_keypoints_2d")) {
      const auto& kp = person["pose_keypoints_2d"];
      if (!kp.is_array()) fail(name, who + ": pose_keypoints_2d is not a list");
      if (!kp.empty() && kp.size() != 3 * map.size())
        fail(name, who + ": pose_keypoints_2d holds " + std::to_string(kp.size()) + " numbers, expected " +
                       std::to_string(3 * map.size()) + " (25 joints × x, y, score) or none");
      for (std::size_t j = 0; j < kp.size() / 3; ++j) {
        for (std::size_t k = 0; k < 3; ++k)
          if (!kp[3 * j + k].is_number()) fail(name, who + ": joint " + std::to_string(j) + " is not numeric");
        const int joint = map[j];
        if (joint < 0) continue;
        const double score = kp[3 * j + 2].get<double>();
        p.keypoints[joint] =
            make_keypoint({kp[3 * j].get<double>(), kp[3 * j + 1].get<double>()}, score, options.keypoints);
      }
    }
    p.update_score_and_box();
    if (p.num_valid() >= options.min_joints) out.push_back(p);
  }
  return out;
}

std::vector<Person2D> read_openpose_json(const std::filesystem::path& file, const OpenPoseOptions& options) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("OpenPose JSON: cannot open " + file.string());
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_openpose_json(ss.str(), file.string(), options);
}

std::vector<std::filesystem::path> list_json_files(const std::filesystem::path& dir) {
  if (!std::filesystem::is_directory(dir)) throw std::runtime_error("OpenPose JSON: no folder " + dir.string());
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.is_regular_file() && e.path().extension() == ".json") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

std::vector<std::vector<PoseView>> read_openpose_sequence(const std::vector<std::filesystem::path>& camera_dirs,
                                                          const std::vector<std::string>& camera_ids, double fps,
                                                          const OpenPoseOptions& options) {
  if (camera_dirs.size() != camera_ids.size())
    throw std::invalid_argument("read_openpose_sequence: one camera id per folder expected");
  if (!(fps > 0)) throw std::invalid_argument("read_openpose_sequence: fps must be positive");
  std::vector<std::vector<std::filesystem::path>> files;
  for (const auto& dir : camera_dirs) {
    files.push_back(list_json_files(dir));
    if (files.back().size() != files.front().size())
      throw std::runtime_error("OpenPose JSON: " + dir.string() + " holds " + std::to_string(files.back().size()) +
                               " frames, " + camera_dirs.front().string() + " holds " +
                               std::to_string(files.front().size()));
  }
  const std::size_t frames = files.empty() ? 0 : files.front().size();
  std::vector<std::vector<PoseView>> out(frames, std::vector<PoseView>(camera_dirs.size()));
  for (std::size_t c = 0; c < camera_dirs.size(); ++c)
    for (std::size_t f = 0; f < frames; ++f) {
      PoseView& v = out[f][c];
      v.camera_id = camera_ids[c];
      v.stamp = from_seconds(static_cast<double>(f) / fps);
      v.persons = read_openpose_json(files[c][f], options);
    }
  return out;
}

std::vector<std::vector<PoseView>> read_pose2sim(const std::filesystem::path& dir, const Rig& rig,
                                                 const OpenPoseOptions& options) {
  std::vector<std::filesystem::path> dirs;
  std::vector<std::string> ids;
  for (const Camera& cam : rig.cameras) {
    std::string folder = cam.id;
    std::erase(folder, '_');
    dirs.push_back(dir / "pose" / (folder + "_json"));
    ids.push_back(cam.id);
  }
  return read_openpose_sequence(dirs, ids, kPose2SimFps, options);
}

std::vector<std::vector<PoseView>> read_pose2sim(const std::filesystem::path& dir, const Rig& rig) {
  OpenPoseOptions options;
  options.format = OpenPoseFormat::kBody25B;
  return read_pose2sim(dir, rig, options);
}

}  // namespace edgescene::eval
