#include "io/poses3d_jsonl.hpp"

#include <nlohmann/json.hpp>
#include <stdexcept>

namespace edgescene::io {

using nlohmann::json;

std::string poses3d_line(long frame, Stamp stamp, const std::vector<Person3D>& persons) {
  json ps = json::array();
  for (const Person3D& p : persons) {
    json joints = json::array();
    for (const Joint3D& j : p.joints)
      joints.push_back(j.valid() ? json::array({j.pos.x(), j.pos.y(), j.pos.z()}) : json(nullptr));
    ps.push_back({{"id", p.id}, {"joints", std::move(joints)}});
  }
  // Keys in this order (nlohmann sorts object keys: "frame" < "persons" < "stamp_ns" would reorder them).
  return R"({"frame":)" + std::to_string(frame) + R"(,"stamp_ns":)" + std::to_string(stamp) + R"(,"persons":)" +
         ps.dump() + "}";
}

Poses3dWriter::Poses3dWriter(const std::filesystem::path& file) : out_(file) {
  if (!out_) throw std::runtime_error("cannot write " + file.string());
}

void Poses3dWriter::write(Stamp stamp, const std::vector<Person3D>& persons) {
  out_ << poses3d_line(frame_++, stamp, persons) << '\n';
  out_.flush();  // a process stopped by a signal leaves complete lines
}

std::vector<Poses3dFrame> read_poses3d(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot read " + file.string());
  std::vector<Poses3dFrame> frames;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.empty()) continue;
    const json j = json::parse(line, nullptr, false);
    const auto bad = [&] {
      return std::runtime_error(file.string() + ":" + std::to_string(n) + ": not a poses3d line");
    };
    if (!j.is_object() || !j.contains("frame") || !j.contains("stamp_ns") || !j.contains("persons") ||
        !j["persons"].is_array())
      throw bad();
    Poses3dFrame f;
    f.frame = j["frame"].get<long>();
    f.stamp = j["stamp_ns"].get<Stamp>();
    for (const json& p : j["persons"]) {
      if (!p.contains("id") || !p.contains("joints") || !p["joints"].is_array()) throw bad();
      Poses3dFrame::Person person;
      person.id = p["id"].get<int>();
      for (const json& q : p["joints"]) {
        if (q.is_null()) {
          person.joints.emplace_back();
        } else {
          if (!q.is_array() || q.size() != 3) throw bad();
          person.joints.emplace_back(Eigen::Vector3d(q[0].get<double>(), q[1].get<double>(), q[2].get<double>()));
        }
      }
      f.persons.push_back(std::move(person));
    }
    frames.push_back(std::move(f));
  }
  return frames;
}

}  // namespace edgescene::io
