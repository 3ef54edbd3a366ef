#include "sim/people.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>

#include "sim/detection_model.hpp"  // mix_seed
#include "sim/walker.hpp"

namespace edgescene::sim {

namespace {

constexpr double kPi = std::numbers::pi;

double wrap(double a) { return std::remainder(a, 2 * kPi); }
double yaw_of(const Eigen::Vector2d& d) { return std::atan2(d.y(), d.x()); }

double bone(int a, int b) {
  for (const Bone& x : bone_priors())
    if ((x.a == a && x.b == b) || (x.a == b && x.b == a)) return x.length;
  throw std::logic_error("people: no bone prior");
}

/// A seated pose in the clip's local frame (facing +x, origin below the seat centre): hip joints
/// above the seat, thighs forward and level, shins down to the floor, torso upright, forearms forward.
Person3D sitting_pose(const Person3D& stand, double s, double seat_height) {
  Person3D p = stand;
  auto& x = p.joints;
  const double thigh = bone(kRHip, kRKnee) * s, shin = bone(kRKnee, kRAnkle) * s;
  const double upper = bone(kRShoulder, kRElbow) * s, fore = bone(kRElbow, kRWrist) * s;
  const double hip_z = seat_height + 0.09 * s;  // hip joint centre above the seat surface
  const Eigen::Vector3d mid(-0.05, 0, hip_z);
  const Eigen::Vector3d shift = mid - stand.joints[kMidHip].pos;
  for (int j : {kNose, kLEye, kREye, kLEar, kREar, kLShoulder, kRShoulder, kNeck, kMidHip, kLHip, kRHip})
    x[j].pos += shift;
  for (auto [hip, knee, ankle] : {std::array{kLHip, kLKnee, kLAnkle}, std::array{kRHip, kRKnee, kRAnkle}}) {
    const Eigen::Vector3d h = x[hip].pos;
    // Thigh forward, slightly down toward a knee height that lets the shin reach the floor.
    const double knee_z = std::min(h.z(), 0.08 * s + shin);
    const double dz = h.z() - knee_z;
    x[knee].pos = h + Eigen::Vector3d(std::sqrt(std::max(0.0, thigh * thigh - dz * dz)), 0, -dz);
    x[ankle].pos = x[knee].pos + Eigen::Vector3d(0.05 * s, 0, -std::sqrt(std::max(0.0, shin * shin - 0.0025 * s * s)));
  }
  for (auto [sh, el, wr] : {std::array{kLShoulder, kLElbow, kLWrist}, std::array{kRShoulder, kRElbow, kRWrist}}) {
    x[el].pos = x[sh].pos + upper * Eigen::Vector3d(0.26, 0, -0.966);
    x[wr].pos = x[el].pos + fore * Eigen::Vector3d(0.94, 0, -0.34);
  }
  return p;
}

Person3D place(const Person3D& local, const Eigen::Vector2d& pos, double yaw) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Person3D p = local;
  for (auto& j : p.joints) j.pos = R * j.pos + Eigen::Vector3d(pos.x(), pos.y(), 0);
  return p;
}

Person3D lerp(const Person3D& a, const Person3D& b, double w) {
  Person3D p = a;
  for (int j = 0; j < kNumJoints; ++j) p.joints[j].pos = (1 - w) * a.joints[j].pos + w * b.joints[j].pos;
  return p;
}

double smooth(double w) { return w * w * (3 - 2 * w); }

/// Restores the limb lengths after a joint-wise blend (local frame, facing +x): knees by two-link
/// inverse kinematics bending forward, elbows and wrists along their blended directions.
void fix_limbs(Person3D& p, double s) {
  auto& x = p.joints;
  const double thigh = bone(kRHip, kRKnee) * s, shin = bone(kRKnee, kRAnkle) * s;
  const double upper = bone(kRShoulder, kRElbow) * s, fore = bone(kRElbow, kRWrist) * s;
  for (auto [hip, knee, ankle] : {std::array{kLHip, kLKnee, kLAnkle}, std::array{kRHip, kRKnee, kRAnkle}}) {
    const Eigen::Vector3d h = x[hip].pos, d = x[ankle].pos - h;
    const double len = std::clamp(d.norm(), 1e-6, thigh + shin - 1e-9);
    const Eigen::Vector3d u = d.normalized();
    const double a = std::acos(std::clamp((thigh * thigh + len * len - shin * shin) / (2 * thigh * len), -1.0, 1.0));
    // Rotate the hip→ankle direction forward (+x) by a about the lateral axis.
    const Eigen::Vector3d r(u.x() * std::cos(a) - u.z() * std::sin(a), u.y(),
                            u.x() * std::sin(a) + u.z() * std::cos(a));
    x[knee].pos = h + thigh * r.normalized();
    x[ankle].pos = x[knee].pos + shin * (h + len * u - x[knee].pos).normalized();
  }
  for (auto [sh, el, wr] : {std::array{kLShoulder, kLElbow, kLWrist}, std::array{kRShoulder, kRElbow, kRWrist}}) {
    x[el].pos = x[sh].pos + upper * (x[el].pos - x[sh].pos).normalized();
    x[wr].pos = x[el].pos + fore * (x[wr].pos - x[el].pos).normalized();
  }
}

Person3D blend_sit(const Person3D& stand, const Person3D& sit, double w, double s) {
  Person3D p = lerp(stand, sit, w);
  fix_limbs(p, s);
  return p;
}

// ---- planning ---------------------------------------------------------------------------------

struct LanePoint {
  Eigen::Vector2d p;
  bool on_x;  ///< on a lane parallel to y (fixed x); otherwise on a lane parallel to x (fixed y)
  double lane;
};

struct Planner {
  const HallScene& scene;
  const PeopleOptions& o;
  std::mt19937_64 rng;
  Eigen::Vector2d offset;  ///< this person's lateral offsets (x on x-lanes, y on y-lanes)
  double speed = 1.2, travel = 1.2, t = 0, clip_t = 0, yaw = 0;
  Eigen::Vector2d pos = Eigen::Vector2d::Zero();
  struct Seg {
    Activity kind;
    double t0, t1;
    Eigen::Vector2d p0, p1;
    double yaw0, yaw1, clip_t0;
    int seat;
  };
  std::vector<Seg> segs;

  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); }

  void turn_to(double target) {
    const double d = wrap(target - yaw);
    if (std::abs(d) < 1e-3) return;
    const double dt = std::abs(d) / o.turn_rate;
    segs.push_back({Activity::kTurn, t, t + dt, pos, pos, yaw, yaw + d, clip_t, -1});
    t += dt;
    yaw += d;
  }
  void walk_to(const Eigen::Vector2d& q) {
    const Eigen::Vector2d d = q - pos;
    const double len = d.norm();
    if (len < 1e-3) return;
    turn_to(yaw_of(d));
    const double dt = len / travel;
    segs.push_back({Activity::kWalk, t, t + dt, pos, q, yaw, yaw, clip_t, -1});
    t += dt;
    clip_t += dt;
    pos = q;
  }
  void stand(double dt, Activity kind = Activity::kStand, int seat = -1) {
    segs.push_back({kind, t, t + dt, pos, pos, yaw, yaw, clip_t, seat});
    t += dt;
  }
  // Lane coordinates with this person's offset.
  double lx(double x) const { return x + offset.x(); }
  double ly(double y) const { return y + offset.y(); }

  LanePoint random_lane_point() {
    const int nx = static_cast<int>(scene.lanes_x.size()), ny = static_cast<int>(scene.lanes_y.size());
    const int k = std::uniform_int_distribution<int>(0, nx + ny - 1)(rng);
    if (k < nx) {
      const double x = lx(scene.lanes_x[k]);
      const double y = ly(uniform(scene.lanes_y.front(), scene.lanes_y.back()));
      return {{x, y}, true, scene.lanes_x[k]};
    }
    const double y = ly(scene.lanes_y[k - nx]);
    const double x = lx(uniform(scene.lanes_x.front(), scene.lanes_x.back()));
    return {{x, y}, false, scene.lanes_y[k - nx]};
  }
  // Route along the lanes from the current lane point `from` to `to` (Manhattan, via one or two corners).
  void route(const LanePoint& from, const LanePoint& to) {
    if (from.on_x && to.on_x) {
      if (from.lane == to.lane) return walk_to(to.p);
      double best = 1e18, yb = 0;
      for (double y : scene.lanes_y) {
        const double c = std::abs(ly(y) - from.p.y()) + std::abs(ly(y) - to.p.y());
        if (c < best) best = c, yb = ly(y);
      }
      walk_to({from.p.x(), yb});
      walk_to({to.p.x(), yb});
      return walk_to(to.p);
    }
    if (!from.on_x && !to.on_x) {
      if (from.lane == to.lane) return walk_to(to.p);
      double best = 1e18, xb = 0;
      for (double x : scene.lanes_x) {
        const double c = std::abs(lx(x) - from.p.x()) + std::abs(lx(x) - to.p.x());
        if (c < best) best = c, xb = lx(x);
      }
      walk_to({xb, from.p.y()});
      walk_to({xb, to.p.y()});
      return walk_to(to.p);
    }
    if (from.on_x)
      walk_to({from.p.x(), to.p.y()});
    else
      walk_to({to.p.x(), from.p.y()});
    walk_to(to.p);
  }
};

// Which side (+1 = +x, −1 = −x) to approach a chair from: away from its nearest neighbour in the same row.
double approach_side(const HallScene& scene, const Seat& st) {
  double side = 1, nearest = 1e9;
  for (const Seat& other : scene.seats)
    if (&other != &st && std::abs(other.position.y() - st.position.y()) < 0.2 &&
        std::abs(other.position.x() - st.position.x()) < nearest) {
      nearest = std::abs(other.position.x() - st.position.x());
      side = other.position.x() > st.position.x() ? -1 : 1;
    }
  return side;
}

// The y-lane behind a sitter (opposite to the facing direction), else the nearest one.
double lane_behind(const HallScene& scene, const Seat& st) {
  double lane = scene.lanes_y.front(), best = 1e18;
  for (double y : scene.lanes_y) {
    const double behind = (y - st.position.y()) * st.facing.y();
    const double c = std::abs(y - st.position.y()) + (behind < 0 ? 0 : 100);
    if (c < best) best = c, lane = y;
  }
  return lane;
}

}  // namespace

People::People(const HallScene& scene, const PeopleOptions& o) : options_(o) {
  if (o.persons < 0 || !(o.speed_min > 0) || o.speed_max < o.speed_min || !(o.scale_min > 0) ||
      o.scale_max < o.scale_min)
    throw std::invalid_argument("People: bad options");
  // Seat reservations [from, to) so that two persons never share a chair; moved chairs are not used.
  std::vector<std::vector<std::pair<double, double>>> busy(scene.seats.size());
  for (int i = 0; i < o.persons; ++i) {
    Planner pl{scene, o, std::mt19937_64(mix_seed(o.seed, 1000 + i)), {}, 1.2, 1.2, 0, 0, 0, {}, {}};
    Script s;
    s.scale = pl.uniform(o.scale_min, o.scale_max);
    WalkerOptions w;
    w.speed = pl.uniform(o.speed_min, o.speed_max);
    w.scale = s.scale;
    s.walk = make_walker_clip(w);
    pl.travel = s.walk.travel_speed;
    WalkerOptions still = w;
    still.speed = 0.05;  // a walker that barely moves stands upright with the arms down
    s.stand_local = walker_pose(0.25, still);
    s.sit_local = sitting_pose(s.stand_local, s.scale, 0.45);
    pl.offset = {pl.uniform(-o.lane_offset_max, o.lane_offset_max), pl.uniform(-o.lane_offset_max, o.lane_offset_max)};
    LanePoint at = pl.random_lane_point();
    pl.pos = at.p;
    pl.yaw = at.on_x ? (pl.uniform(0, 1) < 0.5 ? kPi / 2 : -kPi / 2) : (pl.uniform(0, 1) < 0.5 ? 0 : kPi);
    pl.clip_t = pl.uniform(0, s.walk.duration());
    while (pl.t < o.duration_s) {
      int seat = -1;
      if (!scene.seats.empty() && pl.uniform(0, 1) < o.sit_probability) {
        const int k = std::uniform_int_distribution<int>(0, static_cast<int>(scene.seats.size()) - 1)(pl.rng);
        const bool moved = std::any_of(scene.moves.begin(), scene.moves.end(),
                                       [&](const ObjectMove& m) { return m.object == scene.seats[k].chair; });
        // A generous window: getting there, sitting, leaving.
        const double from = pl.t, to = pl.t + 60;
        const bool free = std::none_of(busy[k].begin(), busy[k].end(),
                                       [&](const auto& r) { return r.first < to && from < r.second; });
        if (!moved && free) seat = k;
      }
      if (seat < 0) {
        const LanePoint to = pl.random_lane_point();
        pl.route(at, to);
        at = to;
        pl.stand(pl.uniform(o.stand_min_s, o.stand_max_s));
        if (pl.uniform(0, 1) < 0.5) pl.turn_to(pl.yaw + pl.uniform(-kPi, kPi));  // looks around
        continue;
      }
      const Seat& st = scene.seats[seat];
      const double t_start = pl.t;
      const Eigen::Vector2d beside = st.position + Eigen::Vector2d(approach_side(scene, st) * 0.45, 0);
      const double lane = lane_behind(scene, st);
      const LanePoint entry{{beside.x(), pl.ly(lane)}, false, lane};
      pl.route(at, entry);
      pl.walk_to(beside);
      pl.walk_to(st.position);
      pl.turn_to(yaw_of(st.facing));
      pl.stand(o.sit_transition_s, Activity::kSitDown, seat);
      pl.stand(pl.uniform(o.sit_min_s, o.sit_max_s), Activity::kSit, seat);
      pl.stand(o.sit_transition_s, Activity::kStandUp, seat);
      busy[seat].push_back({t_start, pl.t + 1});
      pl.walk_to(beside);
      pl.walk_to(entry.p);
      at = entry;
    }
    for (const auto& g : pl.segs)
      s.segments.push_back({g.kind, g.t0, g.t1, g.p0, g.p1, g.yaw0, g.yaw1, g.clip_t0, g.seat});
    if (s.segments.empty()) s.segments.push_back({Activity::kStand, 0, 0, pl.pos, pl.pos, pl.yaw, pl.yaw, 0, -1});
    persons_.push_back(std::move(s));
  }
  plan_spacing();
}

// Spacing: every sample, start from the previous sidestep (decayed toward the script), then push
// pairs closer than the separation apart. Moving pairs are pushed across their relative motion only
// (they pass each other instead of blocking: two people meeting head-on on a lane both step aside,
// each to its own right when exactly aligned); still pairs straight apart. Seated persons (and those
// sitting down or getting up) do not move: the other takes the whole push.
void People::plan_spacing() {
  const int n = size();
  const double dt = 1.0 / options_.spacing_rate_hz;
  const int samples = static_cast<int>(std::ceil(options_.duration_s / dt)) + 2;
  sidestep_.assign(n, std::vector<Eigen::Vector2d>(samples, Eigen::Vector2d::Zero()));
  if (n < 2) return;
  std::vector<Eigen::Vector2d> base(n), prev_base(n), vel(n), d(n, Eigen::Vector2d::Zero());
  std::vector<double> yaw(n);
  std::vector<bool> fixed(n);
  for (int k = 0; k < samples; ++k) {
    const double t = k * dt;
    for (int i = 0; i < n; ++i) {
      const Person3D p = script_pose(i, t);
      base[i] = p.joints[kMidHip].pos.head<2>();
      vel[i] = k ? Eigen::Vector2d((base[i] - prev_base[i]) / dt) : Eigen::Vector2d::Zero();
      const Eigen::Vector3d across = p.joints[kLHip].pos - p.joints[kRHip].pos;
      yaw[i] = std::atan2(-across.x(), across.y());  // facing direction: left hip is to the left
      const Activity a = activity(i, t);
      fixed[i] = a == Activity::kSitDown || a == Activity::kSit || a == Activity::kStandUp;
      d[i] = fixed[i] ? Eigen::Vector2d::Zero() : Eigen::Vector2d((1 - options_.sidestep_return) * d[i]);
    }
    for (int iter = 0; iter < 10; ++iter)
      for (int i = 0; i < n; ++i)
        for (int j = i + 1; j < n; ++j) {
          if (fixed[i] && fixed[j]) continue;
          const Eigen::Vector2d sep = (base[i] + d[i]) - (base[j] + d[j]);
          const double dist = sep.norm();
          const double deficit = options_.min_separation_m - dist;
          if (deficit <= 0) continue;
          Eigen::Vector2d dir = dist > 1e-6 ? Eigen::Vector2d(sep / dist) : Eigen::Vector2d::UnitX();
          const Eigen::Vector2d rel = vel[i] - vel[j];
          if (rel.norm() > 0.2) {
            const Eigen::Vector2d u = rel.normalized();
            Eigen::Vector2d perp = sep - sep.dot(u) * u;
            if (perp.norm() < 0.05) perp = Eigen::Vector2d(std::sin(yaw[i]), -std::cos(yaw[i]));  // i's right
            dir = perp.normalized();
          }
          const double push =
              deficit / std::max(0.2, std::abs(dir.dot(dist > 1e-6 ? Eigen::Vector2d(sep / dist) : dir)));
          const double wi = fixed[i] ? 0 : fixed[j] ? 1 : 0.5;
          d[i] += wi * std::min(push, 0.1) * dir;
          d[j] -= (1 - wi) * std::min(push, 0.1) * dir;
        }
    for (int i = 0; i < n; ++i) {
      if (d[i].norm() > options_.max_sidestep_m) d[i] *= options_.max_sidestep_m / d[i].norm();
      sidestep_[i][k] = d[i];
      prev_base[i] = base[i];
    }
  }
}

Eigen::Vector2d People::sidestep(int i, double t) const {
  const auto& v = sidestep_.at(i);
  const double x = std::max(0.0, t) * options_.spacing_rate_hz;
  const int k = std::min(static_cast<int>(x), static_cast<int>(v.size()) - 2);
  if (k < 0) return Eigen::Vector2d::Zero();
  const double w = std::clamp(x - k, 0.0, 1.0);
  return (1 - w) * v[k] + w * v[k + 1];
}

const People::Segment& People::segment_at(const Script& s, double t, int* index) const {
  const auto it =
      std::upper_bound(s.segments.begin(), s.segments.end(), t, [](double tt, const Segment& g) { return tt < g.t1; });
  const int k =
      it == s.segments.end() ? static_cast<int>(s.segments.size()) - 1 : static_cast<int>(it - s.segments.begin());
  if (index) *index = k;
  return s.segments[k];
}

Person3D People::segment_pose(const Script& s, const Segment& g, double t) const {
  const double dur = g.t1 - g.t0;
  const double w = dur > 0 ? std::clamp((t - g.t0) / dur, 0.0, 1.0) : 1.0;
  switch (g.kind) {
    case Activity::kWalk:
      return place(sample_clip(s.walk, g.clip_t0 + std::max(0.0, t - g.t0)), g.p0 + w * (g.p1 - g.p0), g.yaw0);
    case Activity::kTurn:
      return place(s.stand_local, g.p0, g.yaw0 + smooth(w) * (g.yaw1 - g.yaw0));
    case Activity::kSitDown:
      return place(blend_sit(s.stand_local, s.sit_local, smooth(w), s.scale), g.p0, g.yaw0);
    case Activity::kStandUp:
      return place(blend_sit(s.sit_local, s.stand_local, smooth(w), s.scale), g.p0, g.yaw0);
    case Activity::kSit:
      return place(s.sit_local, g.p0, g.yaw0);
    case Activity::kStand:
    default:
      return place(s.stand_local, g.p0, g.yaw0);
  }
}

Person3D People::blended_pose(const Script& s, int k, double t) const {
  const Segment& g = s.segments[k];
  Person3D p = segment_pose(s, g, std::min(t, g.t1));
  // Blend from where the previous activity ended (itself possibly mid-blend) when it was of another
  // kind (walk → stand, …), so that no joint jumps.
  if (k > 0 && s.segments[k - 1].kind != g.kind && t - g.t0 < options_.blend_s) {
    const Person3D a = blended_pose(s, k - 1, g.t0);
    p = lerp(a, p, smooth(std::clamp((t - g.t0) / options_.blend_s, 0.0, 1.0)));
  }
  return p;
}

Person3D People::script_pose(int i, double t) const {
  const Script& s = persons_.at(i);
  int k = 0;
  segment_at(s, t, &k);
  return blended_pose(s, k, t);
}

Person3D People::pose(int i, double t) const {
  Person3D p = script_pose(i, t);
  if (!sidestep_.empty()) {
    const Eigen::Vector2d d = sidestep(i, t);
    for (auto& j : p.joints) j.pos.head<2>() += d;
  }
  p.id = i;
  p.score = 1;
  for (auto& j : p.joints) j.conf = 1, j.carried = false;
  return p;
}

Activity People::activity(int i, double t) const { return segment_at(persons_.at(i), t, nullptr).kind; }

int People::seat(int i, double t) const { return segment_at(persons_.at(i), t, nullptr).seat; }

}  // namespace edgescene::sim
