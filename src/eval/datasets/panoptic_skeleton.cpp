#include "eval/datasets/panoptic_skeleton.hpp"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "core/calibration_import.hpp"

namespace edgescene::eval {

namespace {

constexpr std::array<int, 19> kCoco19 = {kNeck,   kNose,   kMidHip,    kLShoulder, kLElbow, kLWrist, kLHip,
                                         kLKnee,  kLAnkle, kRShoulder, kRElbow,    kRWrist, kRHip,   kRKnee,
                                         kRAnkle, kLEye,   kLEar,      kREye,      kREar};

[[noreturn]] void fail(const std::string& name, const std::string& what) {
  throw std::runtime_error("Panoptic skeleton " + name + ": " + what);
}

}  // namespace

const std::array<int, 19>& coco19_to_joint() { return kCoco19; }

PanopticFrame parse_panoptic_skeleton(const std::string& text, const std::string& name) {
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    fail(name, std::string("invalid JSON: ") + e.what());
  }
  if (!doc.is_object() || !doc.contains("bodies") || !doc["bodies"].is_array()) fail(name, "no 'bodies' list");
  PanopticFrame out;
  if (doc.contains("univTime") && doc["univTime"].is_number()) out.univ_time_ms = doc["univTime"].get<double>();
  // As int64 nanoseconds: ±9.2·10¹² ms (a cast beyond that is undefined).
  if (!(std::abs(out.univ_time_ms) < 9e12))
    fail(name, "univTime " + std::to_string(out.univ_time_ms) + " is out of range");
  if (doc.contains("fpsType") && doc["fpsType"].is_string()) out.fps_type = doc["fpsType"].get<std::string>();
  out.persons.stamp = from_seconds(out.univ_time_ms / 1000.0);
  int index = 0;
  for (const auto& body : doc["bodies"]) {
    const std::string who = "body " + std::to_string(index++);
    if (!body.is_object() || !body.contains("joints19") || !body["joints19"].is_array())
      fail(name, who + " has no joints19 list");
    const auto& j19 = body["joints19"];
    if (j19.size() != 4 * kCoco19.size())
      fail(name, who + ": joints19 holds " + std::to_string(j19.size()) + " numbers, expected 76 (19 × x, y, z, c)");
    for (const auto& v : j19)
      if (!v.is_number()) fail(name, who + ": joints19 holds a non-number");
    Person3D p;
    p.id = body.contains("id") && body["id"].is_number_integer() ? body["id"].get<int>() : index - 1;
    double conf_sum = 0;
    int n = 0;
    for (std::size_t j = 0; j < kCoco19.size(); ++j) {
      const double c = j19[4 * j + 3].get<double>();
      if (c <= 0) continue;
      Joint3D& J = p.joints[kCoco19[j]];
      J.pos = panoptic_to_world({j19[4 * j].get<double>(), j19[4 * j + 1].get<double>(), j19[4 * j + 2].get<double>()});
      J.conf = c;
      conf_sum += c;
      ++n;
    }
    p.score = n ? conf_sum / n : 0;
    out.persons.persons.push_back(p);
  }
  return out;
}

PanopticFrame read_panoptic_skeleton(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("Panoptic skeleton: cannot open " + file.string());
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_panoptic_skeleton(ss.str(), file.string());
}

}  // namespace edgescene::eval
