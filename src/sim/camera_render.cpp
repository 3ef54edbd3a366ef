#include "sim/camera_render.hpp"

#include <algorithm>
#include <cmath>

#include "core/semantic_classes.hpp"

namespace edgescene::sim {

RayTable make_ray_table(const Camera& cam) {
  RayTable t;
  t.width = cam.image_size.x();
  t.height = cam.image_size.y();
  t.dir.resize(static_cast<std::size_t>(t.width) * t.height);
  t.z_per_t.resize(t.dir.size());
  const Eigen::Matrix3d R = cam.T_world_camera().linear();
  for (int v = 0; v < t.height; ++v)
    for (int u = 0; u < t.width; ++u) {
      const Eigen::Vector2d xn = cam.normalize(Eigen::Vector2d(u, v));
      const Eigen::Vector3d dc(xn.x(), xn.y(), 1.0);
      const double n = dc.norm();
      const std::size_t i = static_cast<std::size_t>(v) * t.width + u;
      t.dir[i] = (R * dc / n).cast<float>();
      t.z_per_t[i] = static_cast<float>(1.0 / n);
    }
  return t;
}

void render_static(const SceneRaycaster& scene, const Camera& cam, const RayTable& rays, DepthImage& depth,
                   LabelImage& labels) {
  depth = DepthImage(rays.width, rays.height, 1, 0.f);
  labels = LabelImage(rays.width, rays.height, 1, -1);
  const Eigen::Vector3d o = cam.center();
  // Screen-space binning: each box is tested only in the 16 × 16 tiles its projection overlaps.
  constexpr int kTile = 16;
  const int tw = (rays.width + kTile - 1) / kTile, th = (rays.height + kTile - 1) / kTile;
  std::vector<std::vector<int>> tiles(static_cast<std::size_t>(tw) * th);
  const auto& boxes = scene.boxes();
  for (int b = 0; b < static_cast<int>(boxes.size()); ++b) {
    const Eigen::Vector3d c = 0.5 * (boxes[b].min + boxes[b].max);
    const Eigen::Vector4i r = sphere_bounds(cam, c, 0.5 * (boxes[b].max - boxes[b].min).norm());
    for (int ty = r[1] / kTile; r[1] <= r[3] && ty <= r[3] / kTile; ++ty)
      for (int tx = r[0] / kTile; r[0] <= r[2] && tx <= r[2] / kTile; ++tx) tiles[ty * tw + tx].push_back(b);
  }
  for (int v = 0; v < rays.height; ++v)
    for (int u = 0; u < rays.width; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * rays.width + u;
      const Eigen::Vector3d d = rays.dir[i].cast<double>();
      // Room surfaces, then the tile's boxes.
      RayHit h;
      const Eigen::Vector3d inv = d.cwiseInverse();
      for (int a = 0; a < 3; ++a) {
        if (d[a] == 0) continue;
        const double t = ((d[a] > 0 ? scene.room_size()[a] : 0.0) - o[a]) * inv[a];
        if (t > 0 && t < h.t) {
          h.t = t;
          h.cls = a == 2 ? (d[a] > 0 ? semantic::kCeiling : semantic::kFloor) : semantic::kWall;
        }
      }
      for (int b : tiles[(v / kTile) * tw + u / kTile]) {
        const double t = intersect_box(o, inv, boxes[b]);
        if (t < h.t) h.t = t, h.cls = boxes[b].cls;
      }
      if (!h.hit()) continue;
      depth.data[i] = static_cast<float>(h.t * rays.z_per_t[i]);
      labels.data[i] = static_cast<std::int8_t>(h.cls);
    }
}

Eigen::Vector4i sphere_bounds(const Camera& cam, const Eigen::Vector3d& c, double r) {
  const int W = cam.image_size.x(), H = cam.image_size.y();
  const Eigen::Vector4i all(0, 0, W - 1, H - 1);
  double x0 = 1e18, y0 = 1e18, x1 = -1e18, y1 = -1e18;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d corner = c + r * Eigen::Vector3d(k & 1 ? 1 : -1, k & 2 ? 1 : -1, k & 4 ? 1 : -1);
    const Eigen::Vector3d Xc = cam.to_camera(corner);
    if (Xc.z() < 0.05) return all;
    const Eigen::Vector2d px = cam.project_camera(Xc);
    x0 = std::min(x0, px.x()), y0 = std::min(y0, px.y()), x1 = std::max(x1, px.x()), y1 = std::max(y1, px.y());
  }
  if (!std::isfinite(x0) || !std::isfinite(y0) || !std::isfinite(x1) || !std::isfinite(y1)) return all;
  // Clamped in double before the cast: far off-axis corners (a body right in front of the lens)
  // project beyond int's range through the distortion polynomial. The cast was undefined there, and
  // the capsule was then dropped from the image.
  const double margin = 3;  // distortion makes the corner hull approximate
  // First pixels clamp to [0, size], last ones to [-1, size - 1]: a hull off the image stays empty.
  auto first = [](double v, int size) { return static_cast<int>(std::clamp(v, 0.0, static_cast<double>(size))); };
  auto last = [](double v, int size) { return static_cast<int>(std::clamp(v, -1.0, size - 1.0)); };
  return {first(std::floor(x0) - margin, W), first(std::floor(y0) - margin, H), last(std::ceil(x1) + margin, W),
          last(std::ceil(y1) + margin, H)};
}

void overlay_bodies(const SceneRaycaster& scene, const Camera& cam, const RayTable& rays, DepthImage& depth,
                    LabelImage& labels, Image<std::int8_t>* person_index) {
  if (person_index) *person_index = Image<std::int8_t>(rays.width, rays.height, 1, -1);
  const Eigen::Vector3d o = cam.center();
  // Capsule by capsule inside its own projected bounds, z-buffered against what the images hold.
  for (int b = 0; b < static_cast<int>(scene.bodies().size()); ++b)
    for (const Capsule& c : scene.bodies()[b].parts) {
      const Eigen::Vector4i r = sphere_bounds(cam, 0.5 * (c.a + c.b), 0.5 * (c.b - c.a).norm() + c.radius);
      for (int v = r[1]; v <= r[3]; ++v)
        for (int u = r[0]; u <= r[2]; ++u) {
          const std::size_t i = static_cast<std::size_t>(v) * rays.width + u;
          const double t = intersect_capsule(o, rays.dir[i].cast<double>(), c);
          if (!(t > 0)) continue;
          const float z = static_cast<float>(t * rays.z_per_t[i]);
          if (depth.data[i] > 0 && z >= depth.data[i]) continue;
          depth.data[i] = z;
          labels.data[i] = semantic::kPerson;
          if (person_index) person_index->data[i] = static_cast<std::int8_t>(b);
        }
    }
}

std::vector<float> unit_normal_pattern(std::size_t n, std::mt19937_64& rng) {
  std::normal_distribution<float> g(0.f, 1.f);
  std::vector<float> v(n);
  for (auto& x : v) x = g(rng);
  return v;
}

void apply_depth_noise(const DepthImage& clean, const std::vector<float>& noise, const DepthNoiseOptions& o,
                       DepthImage& out) {
  out = DepthImage(clean.width, clean.height, 1, 0.f);
  const float k = static_cast<float>(o.subpixel / (o.focal_px * o.baseline));
  const float lo = static_cast<float>(o.min_depth), hi = static_cast<float>(o.max_depth);
  const std::size_t n = std::min(clean.data.size(), noise.size());
  for (std::size_t i = 0; i < n; ++i) {
    const float z = clean.data[i];
    const float zn = z + k * z * z * noise[i];
    out.data[i] = (z >= lo && z <= hi && zn > 0) ? zn : 0.f;
  }
}

namespace {
std::uint8_t thermal_level(int cls, const ThermalOptions& o) {
  const double celsius = cls == semantic::kPerson     ? o.body_celsius
                         : cls == semantic::kComputer ? o.screen_celsius
                                                      : o.ambient_celsius;
  return static_cast<std::uint8_t>(std::clamp(celsius / o.range_celsius * 255.0, 0.0, 255.0));
}
}  // namespace

ImageU8 thermal_image(const LabelImage& labels, const ThermalOptions& o) {
  ImageU8 img(labels.width, labels.height, 1, 0);
  for (std::size_t i = 0; i < labels.data.size(); ++i) img.data[i] = thermal_level(labels.data[i], o);
  return img;
}

ImageU8 render_thermal(const SceneRaycaster& scene, const Camera& cam, const ThermalOptions& o) {
  ImageU8 img(cam.image_size.x(), cam.image_size.y(), 1, 0);
  const Eigen::Vector3d c = cam.center();
  const Eigen::Matrix3d R = cam.T_world_camera().linear();
  auto level = [&](double celsius) {
    return static_cast<std::uint8_t>(std::clamp(celsius / o.range_celsius * 255.0, 0.0, 255.0));
  };
  for (int v = 0; v < img.height; ++v)
    for (int u = 0; u < img.width; ++u) {
      const Eigen::Vector2d xn = cam.normalize(Eigen::Vector2d(u, v));
      const RayHit h = scene.cast(c, (R * Eigen::Vector3d(xn.x(), xn.y(), 1)).normalized());
      const double t = h.cls == semantic::kPerson     ? o.body_celsius
                       : h.cls == semantic::kComputer ? o.screen_celsius
                                                      : o.ambient_celsius;
      img.at(u, v) = level(t);
    }
  return img;
}

}  // namespace edgescene::sim
