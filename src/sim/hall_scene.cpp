// Scene files (YAML) and scene queries: boxes over time, nearest surface class, the prior map.
#include "sim/hall_scene.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "core/semantic_classes.hpp"

namespace edgescene::sim {

namespace {

[[noreturn]] void fail(const std::string& source, const std::string& what) {
  throw std::runtime_error(source + ": " + what);
}

std::vector<double> numbers(const YAML::Node& n, std::size_t count, const std::string& source,
                            const std::string& what) {
  if (!n.IsSequence() || (count && n.size() != count))
    fail(source, what + " must be a list of " + std::to_string(count) + " numbers");
  std::vector<double> v;
  for (const auto& x : n) {
    double d = 0;
    try {
      d = x.as<double>();
    } catch (const YAML::Exception&) {
      fail(source, what + " holds a non-number");
    }
    if (!std::isfinite(d)) fail(source, what + " holds a non-finite number");
    v.push_back(d);
  }
  return v;
}

Eigen::Vector3d vec3(const YAML::Node& n, const std::string& source, const std::string& what) {
  const auto v = numbers(n, 3, source, what);
  return {v[0], v[1], v[2]};
}

int class_of(const YAML::Node& n, const std::string& source, const std::string& what) {
  if (!n.IsScalar()) fail(source, what + ": missing class");
  const int c = semantic::class_from_name(n.Scalar());
  if (c < 0 || c == semantic::kPerson) fail(source, what + ": unknown or unusable class '" + n.Scalar() + "'");
  return c;
}

void add(HallScene& s, const std::string& name, Eigen::Vector3d a, Eigen::Vector3d b, int cls) {
  s.objects.push_back({name, Box{a.cwiseMin(b), a.cwiseMax(b), cls}});
}

/// A chair: a solid seat block (legs and seat, 0.44 m square, 0.45 m high) and a backrest on the side
/// opposite to `facing` (standard office-chair dimensions).
void add_chair(HallScene& s, const std::string& name, const Eigen::Vector2d& at, const Eigen::Vector2d& facing) {
  const double h = 0.22;
  add(s, name, {at.x() - h, at.y() - h, 0}, {at.x() + h, at.y() + h, 0.45}, semantic::kChair);
  const Eigen::Vector2d back = at - facing * (h - 0.03);
  const Eigen::Vector2d side(std::abs(facing.y()), std::abs(facing.x()));
  const Eigen::Vector2d a = back - side * h - facing.cwiseAbs() * 0.03, b = back + side * h + facing.cwiseAbs() * 0.03;
  add(s, name, {a.x(), a.y(), 0.45}, {b.x(), b.y(), 0.92}, semantic::kChair);
  s.seats.push_back({name, at, facing, 0.45});
}

Eigen::Vector2d facing_of(const std::string& f, const std::string& source) {
  if (f == "+x") return {1, 0};
  if (f == "-x") return {-1, 0};
  if (f == "+y") return {0, 1};
  if (f == "-y") return {0, -1};
  fail(source, "chair facing must be +x, -x, +y or -y, got '" + f + "'");
}

/// 1.6 × 0.8 m table (top 0.70–0.75 m, two leg panels), a screen on it, four chairs.
void add_table(HallScene& s, const std::string& name, const Eigen::Vector2d& c) {
  const double hx = 0.8, hy = 0.4;
  add(s, name, {c.x() - hx, c.y() - hy, 0.70}, {c.x() + hx, c.y() + hy, 0.75}, semantic::kTable);
  for (double sx : {-1.0, 1.0})
    add(s, name, {c.x() + sx * (hx - 0.05) - 0.03, c.y() - hy + 0.05, 0},
        {c.x() + sx * (hx - 0.05) + 0.03, c.y() + hy - 0.05, 0.70}, semantic::kTable);
  add(s, name + "_screen", {c.x() - 0.28, c.y() - 0.03, 0.75}, {c.x() + 0.28, c.y() + 0.03, 1.10}, semantic::kComputer);
  int k = 0;
  for (double sy : {-1.0, 1.0})
    for (double sx : {-1.0, 1.0})
      add_chair(s, name + "_chair_" + std::to_string(k++), {c.x() + sx * 0.4, c.y() + sy * (hy + 0.30)}, {0, -sy});
}

double box_distance(const Box& b, const Eigen::Vector3d& p) {
  const Eigen::Vector3d d = (b.min - p).cwiseMax(p - b.max).cwiseMax(Eigen::Vector3d::Zero());
  return d.norm();
}

}  // namespace

std::vector<Box> HallScene::boxes_at(double t) const {
  std::vector<Box> out;
  out.reserve(objects.size());
  for (const auto& o : objects) {
    Box b = o.box;
    for (const auto& m : moves)
      if (m.object == o.name && t >= m.at_s) b.min += m.offset, b.max += m.offset;
    out.push_back(b);
  }
  return out;
}

std::vector<Box> HallScene::object_boxes(const std::string& name, double t) const {
  std::vector<Box> out;
  const auto all = boxes_at(t);
  for (std::size_t i = 0; i < objects.size(); ++i)
    if (objects[i].name == name) out.push_back(all[i]);
  return out;
}

int HallScene::moves_done(double t) const {
  return static_cast<int>(std::count_if(moves.begin(), moves.end(), [&](const ObjectMove& m) { return t >= m.at_s; }));
}

HallScene parse_hall_scene(const std::string& text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    fail(source, std::string("not valid YAML: ") + e.what());
  }
  if (!root.IsMap()) fail(source, "expected a mapping with 'hall'");
  HallScene s;
  if (!root["hall"] || !root["hall"]["size"]) fail(source, "missing hall.size");
  s.size = vec3(root["hall"]["size"], source, "hall.size");
  if ((s.size.array() <= 0.5).any()) fail(source, "hall.size must be larger than 0.5 m on every axis");
  if (const auto lanes = root["lanes"]) {
    if (lanes["x"]) s.lanes_x = numbers(lanes["x"], 0, source, "lanes.x");
    if (lanes["y"]) s.lanes_y = numbers(lanes["y"], 0, source, "lanes.y");
  }
  if (s.lanes_x.empty() || s.lanes_y.empty()) fail(source, "lanes.x and lanes.y need at least one lane each");
  for (double x : s.lanes_x)
    if (x <= 0 || x >= s.size.x()) fail(source, "lane x = " + std::to_string(x) + " is outside the hall");
  for (double y : s.lanes_y)
    if (y <= 0 || y >= s.size.y()) fail(source, "lane y = " + std::to_string(y) + " is outside the hall");
  for (const auto& t : root["tables"]) {
    const std::string name = t["name"] ? t["name"].Scalar() : "table_" + std::to_string(s.objects.size());
    const auto c = numbers(t["center"], 2, source, "table '" + name + "' center");
    add_table(s, name, {c[0], c[1]});
  }
  for (const auto& c : root["chairs"]) {
    const std::string name = c["name"] ? c["name"].Scalar() : "chair_" + std::to_string(s.seats.size());
    const auto at = numbers(c["at"], 2, source, "chair '" + name + "' at");
    add_chair(s, name, {at[0], at[1]}, facing_of(c["facing"] ? c["facing"].Scalar() : "", source));
  }
  for (const auto& o : root["objects"]) {
    const std::string name = o["name"] ? o["name"].Scalar() : "object_" + std::to_string(s.objects.size());
    add(s, name, vec3(o["min"], source, "object '" + name + "' min"),
        vec3(o["max"], source, "object '" + name + "' max"), class_of(o["class"], source, "object '" + name + "'"));
  }
  for (const auto& m : root["moves"]) {
    ObjectMove mv;
    if (!m["object"]) fail(source, "a move needs 'object'");
    mv.object = m["object"].Scalar();
    if (std::none_of(s.objects.begin(), s.objects.end(), [&](const SceneObject& o) { return o.name == mv.object; }))
      fail(source, "move of unknown object '" + mv.object + "'");
    try {
      mv.at_s = m["at_s"] ? m["at_s"].as<double>() : 0.0;
    } catch (const YAML::Exception&) {
      fail(source, "move '" + mv.object + "': at_s is not a number");
    }
    mv.offset = vec3(m["by"], source, "move '" + mv.object + "' by");
    s.moves.push_back(mv);
  }
  return s;
}

HallScene load_hall_scene(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path.string() + ": cannot read the scene file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_hall_scene(ss.str(), path.string());
}

HallScene default_hall() { return parse_hall_scene(default_hall_yaml(), "embedded default hall"); }

int surface_class_near(const HallScene& s, const Eigen::Vector3d& p, double t, double tol, std::vector<int>* cand) {
  int best = -1;
  double best_d = tol;
  auto consider = [&](double d, int cls) {
    if (d > tol) return;
    if (cand) cand->push_back(cls);
    if (d <= best_d) best_d = d, best = cls;
  };
  if (cand) cand->clear();
  for (const Box& b : s.boxes_at(t)) consider(box_distance(b, p), b.cls);
  consider(std::abs(p.z()), semantic::kFloor);
  consider(std::abs(s.size.z() - p.z()), semantic::kCeiling);
  consider(std::min({std::abs(p.x()), std::abs(s.size.x() - p.x()), std::abs(p.y()), std::abs(s.size.y() - p.y())}),
           semantic::kWall);
  return best;
}

void prior_points(const HallScene& s, std::vector<Eigen::Vector3f>& pts, std::vector<int>& labels,
                  const PriorPointsOptions& o) {
  pts.clear();
  labels.clear();
  const double h = o.spacing;
  // Building elements (doors, windows) win over the wall they sit in.
  std::vector<Box> elements;
  for (const auto& ob : s.objects)
    if (ob.box.cls == semantic::kDoor || ob.box.cls == semantic::kWindow) elements.push_back(ob.box);
  auto label_at = [&](const Eigen::Vector3d& p, int base) {
    for (const Box& b : elements)
      if (box_distance(b, p) <= h) return b.cls;
    return base;
  };
  auto plane = [&](int axis, double at, int base) {
    const int a = (axis + 1) % 3, b = (axis + 2) % 3;
    for (double u = h / 2; u < s.size[a]; u += h)
      for (double v = h / 2; v < s.size[b]; v += h) {
        Eigen::Vector3d p;
        p[axis] = at;
        p[a] = u;
        p[b] = v;
        pts.push_back(p.cast<float>());
        labels.push_back(label_at(p, base));
      }
  };
  plane(2, 0.0, semantic::kFloor);
  plane(2, s.size.z(), semantic::kCeiling);
  plane(0, 0.0, semantic::kWall);
  plane(0, s.size.x(), semantic::kWall);
  plane(1, 0.0, semantic::kWall);
  plane(1, s.size.y(), semantic::kWall);
}

}  // namespace edgescene::sim
