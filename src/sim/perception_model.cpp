#include "sim/perception_model.hpp"

#include <algorithm>
#include <cmath>

#include "core/skeleton.hpp"

namespace edgescene::sim {

namespace {

// A generic upright person in box-relative coordinates (x right, y down), for false positive crops.
constexpr std::array<std::array<double, 2>, sensor::kCocoJoints> kTemplate = {{{0.50, 0.07},
                                                                               {0.53, 0.05},
                                                                               {0.47, 0.05},
                                                                               {0.57, 0.07},
                                                                               {0.43, 0.07},
                                                                               {0.68, 0.20},
                                                                               {0.32, 0.20},
                                                                               {0.75, 0.36},
                                                                               {0.25, 0.36},
                                                                               {0.78, 0.50},
                                                                               {0.22, 0.50},
                                                                               {0.60, 0.52},
                                                                               {0.40, 0.52},
                                                                               {0.60, 0.73},
                                                                               {0.40, 0.73},
                                                                               {0.60, 0.94},
                                                                               {0.40, 0.94}}};

double cell_px(const sensor::JointHeatmaps& h) { return h.grid_to_image(0, 0); }

}  // namespace

double PersonInView::visible_fraction() const {
  return static_cast<double>(std::count(vis.begin(), vis.end(), JointVisibility::kVisible)) / sensor::kCocoJoints;
}

void set_crop(sensor::JointHeatmaps& h, const Eigen::Vector4d& box, const PerceptionOptions& o) {
  h.width = h.height = o.grid;
  h.heat.assign(static_cast<std::size_t>(sensor::kCocoJoints) * o.grid * o.grid, 0.f);
  const Eigen::Vector2d c(0.5 * (box[0] + box[2]), 0.5 * (box[1] + box[3]));
  const double side = o.crop_scale * std::max(box[2] - box[0], box[3] - box[1]);
  const double cell = side / o.grid;
  const double x0 = c.x() - side / 2, y0 = c.y() - side / 2;
  h.grid_to_image << cell, 0, x0 + 0.5 * cell, 0, cell, y0 + 0.5 * cell;
  h.box = box;
}

void draw_joint(sensor::JointHeatmaps& h, int k, const Eigen::Vector2d& px, double sigma_px, double amp) {
  const double cell = cell_px(h);
  if (!(cell > 0) || !(sigma_px > 0)) return;
  const double gx = (px.x() - h.grid_to_image(0, 2)) / cell, gy = (px.y() - h.grid_to_image(1, 2)) / cell;
  const double s = sigma_px / cell, inv = 1.0 / (2 * s * s);
  const int r = static_cast<int>(std::ceil(3 * s));
  const int cx = static_cast<int>(std::lround(gx)), cy = static_cast<int>(std::lround(gy));
  float* plane = h.joint(k);
  for (int y = std::max(0, cy - r); y <= std::min(h.height - 1, cy + r); ++y)
    for (int x = std::max(0, cx - r); x <= std::min(h.width - 1, cx + r); ++x) {
      const double d2 = (x - gx) * (x - gx) + (y - gy) * (y - gy);
      const float v = static_cast<float>(amp * std::exp(-d2 * inv));
      float& cellv = plane[static_cast<std::size_t>(y) * h.width + x];
      cellv = std::max(cellv, v);
    }
}

PersonCrops perceive_persons(const Camera& cam, const std::vector<PersonInView>& truth, const PerceptionOptions& o,
                             std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  PersonCrops out;
  const double W = cam.image_size.x(), H = cam.image_size.y();
  for (const PersonInView& p : truth) {
    // The box: extent of the joints in the image, with margins for the head top and the feet.
    double x0 = 1e18, y0 = 1e18, x1 = -1e18, y1 = -1e18;
    int in_image = 0;
    for (int k = 0; k < sensor::kCocoJoints; ++k) {
      if (p.vis[k] == JointVisibility::kOutside) continue;
      ++in_image;
      x0 = std::min(x0, p.px[k].x()), y0 = std::min(y0, p.px[k].y());
      x1 = std::max(x1, p.px[k].x()), y1 = std::max(y1, p.px[k].y());
    }
    if (in_image < 3) continue;
    const double h = y1 - y0, m = o.box_margin * std::max(h, x1 - x0);
    if (h < o.min_box_height_px) continue;
    const double vf = p.visible_fraction();
    const double ramp =
        std::clamp((vf - o.min_visible_fraction) / (o.full_visible_fraction - o.min_visible_fraction), 0.0, 1.0);
    if (!(unit(rng) < (1 - o.miss_probability) * ramp)) continue;
    Eigen::Vector4d box(x0 - m, y0 - m, x1 + m, y1 + m);
    for (int e = 0; e < 4; ++e) box[e] += o.box_jitter * h * gauss(rng);
    box[0] = std::clamp(box[0], 0.0, W - 1), box[2] = std::clamp(box[2], 0.0, W - 1);
    box[1] = std::clamp(box[1], 0.0, H - 1), box[3] = std::clamp(box[3], 0.0, H - 1);
    if (box[2] - box[0] < 2 || box[3] - box[1] < 2) continue;
    sensor::JointHeatmaps hm;
    set_crop(hm, box, o);
    hm.box_score = std::clamp(0.5 + 0.5 * vf + 0.05 * gauss(rng), 0.3, 0.99);
    const bool swap = unit(rng) < o.swap_probability;
    const double w = std::clamp((p.distance - o.near_m) / (o.far_m - o.near_m), 0.0, 1.0);
    const double conf = o.conf_near + w * (o.conf_far - o.conf_near);
    const double sigma = o.rel_sigma * h + o.sigma_px_per_m * p.distance;
    const double blob = std::max(o.min_blob_sigma_cells * cell_px(hm), sigma);
    for (int k = 0; k < sensor::kCocoJoints; ++k) {
      const int channel = swap ? mirror_joint(k) : k;
      if (p.vis[k] == JointVisibility::kOutside) continue;
      if (p.vis[k] == JointVisibility::kVisible) {
        const Eigen::Vector2d at = p.px[k] + sigma * Eigen::Vector2d(gauss(rng), gauss(rng));
        const double amp = unit(rng) < o.joint_miss_probability
                               ? 0.05 + 0.2 * unit(rng)
                               : std::clamp(conf + o.conf_jitter * (2 * unit(rng) - 1), 0.0, 1.0);
        draw_joint(hm, channel, at, blob, amp);
        continue;
      }
      // Occluded: collapse toward the visible side.
      int anchor = -1;
      const int mk = mirror_joint(k);
      if (p.vis[mk] == JointVisibility::kVisible)
        anchor = mk;
      else {
        double best = 1e18;
        for (int j = 0; j < sensor::kCocoJoints; ++j)
          if (p.vis[j] == JointVisibility::kVisible && (p.px[j] - p.px[k]).squaredNorm() < best)
            best = (p.px[j] - p.px[k]).squaredNorm(), anchor = j;
      }
      if (anchor < 0) continue;  // nothing visible to collapse onto: no response
      const double lambda = o.collapse_min + (o.collapse_max - o.collapse_min) * unit(rng);
      const Eigen::Vector2d at =
          p.px[k] + lambda * (p.px[anchor] - p.px[k]) + sigma * Eigen::Vector2d(gauss(rng), gauss(rng));
      const double amp = o.occluded_conf_min + (o.occluded_conf_max - o.occluded_conf_min) * unit(rng);
      draw_joint(hm, channel, at, o.occluded_sigma_factor * blob, amp);
    }
    out.crops.push_back(std::move(hm));
    out.labels.push_back(p.person);
  }
  // False positives: a person-like response somewhere in the image.
  const int fps = std::poisson_distribution<int>(o.false_positive_rate)(rng);
  for (int f = 0; f < fps; ++f) {
    const double h = 60 + 160 * unit(rng), w = 0.4 * h;
    const double x = unit(rng) * std::max(1.0, W - w), y = unit(rng) * std::max(1.0, H - h);
    sensor::JointHeatmaps hm;
    set_crop(hm, {x, y, std::min(W - 1, x + w), std::min(H - 1, y + h)}, o);
    hm.box_score = 0.3 + 0.2 * unit(rng);
    const double sigma = o.rel_sigma * h * 3;
    for (int k = 0; k < sensor::kCocoJoints; ++k) {
      const Eigen::Vector2d at(x + kTemplate[k][0] * w + sigma * gauss(rng),
                               y + kTemplate[k][1] * h + sigma * gauss(rng));
      draw_joint(hm, k, at, std::max(o.min_blob_sigma_cells * cell_px(hm), sigma), 0.3 + 0.2 * unit(rng));
    }
    out.crops.push_back(std::move(hm));
    out.labels.push_back(-1);
  }
  return out;
}

sensor::ClassLogits segmentation_logits(const LabelImage& labels, int C, const PerceptionOptions& o,
                                        std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<float> gauss(0.f, 1.f);
  sensor::ClassLogits L;
  const int ds = std::max(1, o.logits_downsample);
  L.width = (labels.width + ds - 1) / ds;
  L.height = (labels.height + ds - 1) / ds;
  L.num_classes = C;
  L.image_width = labels.width;
  L.image_height = labels.height;
  L.data.assign(static_cast<std::size_t>(C) * L.width * L.height, 0.f);
  const std::size_t plane = static_cast<std::size_t>(L.width) * L.height;
  auto label_at = [&](int u, int v) -> int {
    u = std::clamp(u, 0, labels.width - 1), v = std::clamp(v, 0, labels.height - 1);
    const int l = labels.at(u, v);
    return l >= 0 && l < C ? l : 0;
  };
  const int b = o.boundary_px;
  for (int gy = 0; gy < L.height; ++gy)
    for (int gx = 0; gx < L.width; ++gx) {
      const int u = static_cast<int>(std::lround((gx + 0.5) * labels.width / L.width - 0.5));
      const int v = static_cast<int>(std::lround((gy + 0.5) * labels.height / L.height - 0.5));
      int shown = label_at(u, v);
      const int n[4] = {label_at(u - b, v), label_at(u + b, v), label_at(u, v - b), label_at(u, v + b)};
      int other = -1, count = 0;
      for (int x : n)
        if (x != shown && unit(rng) < 1.0 / ++count) other = x;  // a uniformly chosen differing neighbour
      if (other >= 0 && unit(rng) < o.boundary_error_probability) shown = other;
      const std::size_t i = static_cast<std::size_t>(gy) * L.width + gx;
      for (int c = 0; c < C; ++c) L.data[c * plane + i] = static_cast<float>(o.logit_noise) * gauss(rng);
      L.data[shown * plane + i] += static_cast<float>(o.logit_margin + o.logit_margin_sigma * gauss(rng));
    }
  return L;
}

}  // namespace edgescene::sim
