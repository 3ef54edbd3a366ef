// Writes the codec fuzz target's seed corpus: small valid encodings of every message type and record
// kind (quantised and float joints, clouds with top-k and every class, far points, restampable
// encodings), one file each. `scripts/fuzz --write-corpus` runs it into fuzz/corpus/codec/.
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "net/codec.hpp"

namespace {

using namespace edgescene;
using namespace edgescene::net;

PoseView poses(int persons, int variant) {
  PoseView v;
  v.camera_id = "cam_0" + std::to_string(variant % 10);
  v.stamp = 1'000'000'000LL * (variant + 1);
  v.feedback_delay = variant % 2 ? 0.04 : -1;
  for (int p = 0; p < persons; ++p) {
    Person2D q;
    for (int j = 0; j < kNumJoints; j += 1 + variant % 3) {
      Keypoint2D& k = q.keypoints[j];
      k.px = {50.5 + 20 * j + p, 300.25 - 7 * j};
      k.conf = 0.2 + 0.04 * j;
      k.cov << 3 + j, 0.25, 0.25, 2;
      k.depth = variant % 2 ? 2.0 + 0.1 * j : 0;
      k.depth_sigma = k.depth > 0 ? 0.05 : 0;
      k.occluded = j % 4 == 1;
    }
    q.score = 0.6;
    q.box = {10, 20, 200 + p, 400};
    q.track_id = p == 0 ? -1 : p + variant;
    v.persons.push_back(q);
  }
  return v;
}

SemanticCloud cloud(int n, int variant) {
  SemanticCloud c;
  c.sensor_id = "cam_1" + std::to_string(variant % 10);
  c.stamp = 77 + variant;
  for (int i = 0; i < n; ++i) {
    const float far = variant == 3 && i == 0 ? 120.f : 1.f;  // a far point grows the step
    c.push_back_label({0.01f * i * far, 1.5f - 0.02f * i, 0.5f + 0.003f * i}, (i + variant) % c.num_classes,
                      0.5f + 0.02f * i);
  }
  return c;
}

Feedback feedback(int persons, int variant) {
  Feedback f;
  f.camera_id = "cam_2" + std::to_string(variant % 10);
  f.sensor_stamp = 5'000 + variant;
  f.predicted_delay = 0.05 + 0.01 * variant;
  for (int p = 0; p < persons; ++p) {
    FeedbackPerson fp;
    fp.track_id = 3 + p;
    fp.box = {1, 2, 300, 400};
    for (int j = 0; j < kNumJoints; j += 2) {
      fp.joints[j].px = {12.5 + 30 * j, 400.75 - 11 * j};
      fp.joints[j].score = 0.03 * (j + 1);
      fp.joints[j].occluded = j % 3 == 0;
      fp.joints[j].cov << 9 + j, 1, 1, 16;
    }
    if (variant == 2) fp.joints[4].px.x() = -9000;  // beyond the quantised range: float record
    f.persons.push_back(fp);
  }
  return f;
}

Persons3D persons3d(int persons, int variant) {
  Persons3D ps;
  ps.stamp = 9'000 + variant;
  for (int p = 0; p < persons; ++p) {
    Person3D q;
    q.id = p + variant;
    q.views = 2 + p;
    q.score = 0.8;
    for (int j = 0; j < kNumJoints; j += 1 + variant) {
      q.joints[j].pos = {0.1 * j, -0.2 * p, 1.0 + 0.05 * j};
      q.joints[j].conf = 0.9;
      q.joints[j].carried = j % 5 == 0;
      q.joints[j].cov = Eigen::Matrix3d::Identity() * 1e-4;
    }
    ps.persons.push_back(q);
  }
  return ps;
}

map::MapUpdate map_update(int n, int variant) {
  map::MapUpdate m;
  m.stamp = 11 + variant;
  for (int i = 0; i < n; ++i)
    m.voxels.push_back({1000ull * i + variant, {0.05f * i, 1.05f, 0.25f}, i % 16, 0.5f + 0.01f * i, i % 3 == 0});
  m.changed.assign(m.voxels.begin(), m.voxels.begin() + n / 2);
  for (int i = 0; i < variant + 1; ++i) m.removed.push_back(777ull + 13 * i);  // odd counts: any alignment
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: write_codec_corpus DIR\n");
    return 2;
  }
  const std::string dir = argv[1];
  int written = 0;
  auto put = [&](const std::string& name, const Bytes& b) {
    std::ofstream out(dir + "/" + name, std::ios::binary);
    out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
    if (!out) {
      std::fprintf(stderr, "write_codec_corpus: cannot write %s/%s\n", dir.c_str(), name.c_str());
      std::exit(1);
    }
    ++written;
  };
  CodecOptions floats, all_classes, top1;
  floats.quantise_joints = false;
  all_classes.cloud_top_k = 255;
  top1.cloud_top_k = 1;
  for (int v = 0; v < 4; ++v) {
    const std::string s = std::to_string(v);
    put("poses_q_" + s, encode(poses(v, v), Header{std::uint64_t(v), 100 + v}));
    put("poses_f_" + s, encode(poses(v, v), Header{std::uint64_t(v), 200 + v}, floats));
    put("cloud_top3_" + s, encode(cloud(4 * v, v), Header{std::uint64_t(v), 300}));
    put("cloud_all_" + s, encode(cloud(2 * v + 1, v), Header{1, 301}, all_classes));
    put("feedback_q_" + s, encode(feedback(v, v), Header{std::uint64_t(v), 400}));
    put("feedback_f_" + s, encode(feedback(v, v), Header{std::uint64_t(v), 401}, floats));
    put("persons_" + s, encode(persons3d(v, v), Header{std::uint64_t(v), 500}));
    put("map_" + s, encode(map_update(2 * v, v), Header{std::uint64_t(v), 600}));
  }
  put("cloud_top1", encode(cloud(5, 1), {}, top1));
  put("poses_restampable", encode_restampable(poses(2, 1)));
  put("cloud_restampable", encode_restampable(cloud(3, 2)));
  put("feedback_restampable", encode_restampable(feedback(1, 1)));
  put("persons_restampable", encode_restampable(persons3d(1, 1)));
  put("map_restampable", encode_restampable(map_update(3, 1)));
  std::fprintf(stderr, "write_codec_corpus: %d messages into %s\n", written, dir.c_str());
  return 0;
}
