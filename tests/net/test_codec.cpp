// Schema round trips, the cloud's quantisation, and the verifier on truncated/garbled buffers.
#include <gtest/gtest.h>

#include <functional>
#include <numeric>
#include <random>

#include "messages_generated.h"  // to build malformed-but-verifiable buffers
#include "net/codec.hpp"

namespace edgescene::net {
namespace {

PoseView sample_view() {
  PoseView v;
  v.camera_id = "cam_07";
  v.stamp = 1'234'567'890'123;
  v.feedback_delay = 0.042;
  for (int p = 0; p < 3; ++p) {
    Person2D q;
    for (int j = 0; j < kNumJoints; ++j) {
      Keypoint2D& k = q.keypoints[j];
      if ((j + p) % 5 == 0) continue;  // some joints missing
      k.px = {100.25 + 10 * j + p, 200.5 - 3 * j};
      k.conf = 0.3 + 0.03 * j;
      k.cov << 4.0 + j, 0.5, 0.5, 3.0;
      k.depth = 2.5 + 0.01 * j;
      k.depth_sigma = 0.08;
      k.occluded = j == 3;
    }
    q.update_score_and_box();
    q.track_id = p == 1 ? 12 : -1;
    v.persons.push_back(q);
  }
  return v;
}

CodecOptions float_records() {
  CodecOptions o;
  o.quantise_joints = false;
  return o;
}

template <class T>
T round_trip(const T& in, Header h = {}, const CodecOptions& options = {}) {
  const Bytes b = encode(in, h, options);
  std::string why;
  auto m = decode(b, &why);
  EXPECT_TRUE(m) << why;
  EXPECT_EQ(m->header.seq, h.seq);
  EXPECT_EQ(m->header.sent, h.sent);
  EXPECT_TRUE(std::holds_alternative<T>(m->body));
  return std::get<T>(m->body);
}

// The float record (the only one before Keypoint25DQ; old recordings hold it) still round-trips.
TEST(Codec, PoseListFloatRecordRoundTrip) {
  const PoseView in = sample_view();
  const PoseView out = round_trip(in, Header{41, 99}, float_records());
  EXPECT_EQ(out.camera_id, in.camera_id);
  EXPECT_EQ(out.stamp, in.stamp);
  EXPECT_NEAR(out.feedback_delay, in.feedback_delay, 1e-7);
  ASSERT_EQ(out.persons.size(), in.persons.size());
  for (std::size_t p = 0; p < in.persons.size(); ++p) {
    EXPECT_EQ(out.persons[p].track_id, in.persons[p].track_id);
    EXPECT_NEAR(out.persons[p].score, in.persons[p].score, 1e-6);
    EXPECT_TRUE(out.persons[p].box.isApprox(in.persons[p].box, 1e-6));
    for (int j = 0; j < kNumJoints; ++j) {
      const Keypoint2D &a = in.persons[p].keypoints[j], &b = out.persons[p].keypoints[j];
      EXPECT_EQ(a.valid(), b.valid());
      EXPECT_NEAR((a.px - b.px).norm(), 0, 1e-4);  // float: 0.1 µpx-scale at these magnitudes
      EXPECT_NEAR(a.conf, b.conf, 1e-6);
      EXPECT_NEAR((a.cov - b.cov).norm(), 0, 1e-5);
      EXPECT_NEAR(a.depth, b.depth, 1e-6);
      EXPECT_NEAR(a.depth_sigma, b.depth_sigma, 1e-7);
      EXPECT_EQ(a.occluded, b.occluded);
    }
  }
}

// Bounds of the quantised record: half a step of each field (pixels 1/8 px, depth 1 mm, conf 1/255),
// float16's half-ulp (2^-11 relative) on the covariance; flags and missing joints exact.
void expect_within_steps(const Keypoint2D& a, const Keypoint2D& b) {
  EXPECT_EQ(a.valid(), b.valid());
  EXPECT_LE((a.px - b.px).cwiseAbs().maxCoeff(), 1.0 / 16 + 1e-9);
  EXPECT_LE(std::abs(a.conf - b.conf), 0.5 / 255 + 1e-9);
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 2; ++c) EXPECT_LE(std::abs(a.cov(r, c) - b.cov(r, c)), std::abs(a.cov(r, c)) * 0x1p-11 + 1e-9);
  EXPECT_EQ(b.cov(0, 1), b.cov(1, 0));
  EXPECT_LE(std::abs(a.depth - b.depth), 0.0005 + 1e-9);
  EXPECT_LE(std::abs(a.depth_sigma - b.depth_sigma), 0.0005 + 1e-9);
  EXPECT_EQ(a.depth > 0, b.depth > 0);
  EXPECT_EQ(a.occluded, b.occluded);
}

TEST(Codec, PoseListQuantisedRecordBoundsAndSize) {
  const PoseView in = sample_view();
  const PoseView out = round_trip(in, Header{41, 99});  // the default: quantised
  EXPECT_EQ(out.camera_id, in.camera_id);
  EXPECT_EQ(out.stamp, in.stamp);
  ASSERT_EQ(out.persons.size(), in.persons.size());
  for (std::size_t p = 0; p < in.persons.size(); ++p) {
    EXPECT_EQ(out.persons[p].track_id, in.persons[p].track_id);
    EXPECT_NEAR(out.persons[p].score, in.persons[p].score, 1e-6);
    for (int j = 0; j < kNumJoints; ++j) expect_within_steps(in.persons[p].keypoints[j], out.persons[p].keypoints[j]);
  }
  // 20 B less per joint slot (36 → 16), give or take the vectors' alignment padding.
  const std::size_t slots = in.persons.size() * kNumJoints;
  const std::size_t saved = encode(in, {}, float_records()).size() - encode(in).size();
  EXPECT_GE(saved, 20 * slots - 8 * in.persons.size());
  EXPECT_LE(saved, 20 * slots + 8 * in.persons.size());
}

TEST(Codec, QuantisedRecordKeepsSmallValuesAndEdges) {
  PoseView v;
  v.camera_id = "cam_00";
  Person2D p;
  Keypoint2D& k = p.keypoints[0];
  k.px = {4095.8, -4095.9};           // the range's edges
  k.conf = 1e-4;                      // tiny but present: must not become "missing"
  k.cov << 0.3, -0.299, -0.299, 0.3;  // positive definite, nearly singular: still so after float16
  k.depth = 0.0012;
  k.depth_sigma = 0.15;
  k.occluded = true;
  v.persons.push_back(p);
  const Keypoint2D o = round_trip(v).persons[0].keypoints[0];
  EXPECT_TRUE(o.valid());
  EXPECT_LE(o.conf, 1.0 / 255 + 1e-12);
  EXPECT_LE((o.px - k.px).cwiseAbs().maxCoeff(), 1.0 / 16 + 1e-9);
  EXPECT_GT(o.cov(0, 0) * o.cov(1, 1) - o.cov(0, 1) * o.cov(1, 0), 0);  // still positive definite
  EXPECT_NEAR(o.depth, 0.001, 1e-12);
  EXPECT_TRUE(o.occluded);
}

// A person whose values do not fit the quantised record is sent as floats, exactly as before; the
// other persons of the list stay quantised.
TEST(Codec, UnrepresentablePersonsFallBackToTheFloatRecord) {
  const PoseView base = sample_view();
  auto bytes_with = [&](auto change) {
    PoseView v = base;
    change(v.persons[1].keypoints[4]);
    const PoseView out = round_trip(v);
    const Keypoint2D &a = v.persons[1].keypoints[4], &b = out.persons[1].keypoints[4];
    EXPECT_NEAR((a.px - b.px).norm(), 0, 1e-3);  // float precision, not 1/8 px
    EXPECT_NEAR(a.conf, b.conf, 1e-6);
    EXPECT_NEAR((a.cov - b.cov).norm(), 0, 1e-4 * a.cov.norm());
    EXPECT_NEAR(a.depth, b.depth, 1e-5);
    for (int j = 0; j < kNumJoints; ++j) expect_within_steps(v.persons[0].keypoints[j], out.persons[0].keypoints[j]);
    return encode(v).size();
  };
  const std::size_t quantised = encode(base).size();
  const std::size_t one_float_person = 20 * kNumJoints;  // 36 B instead of 16 B per slot
  for (auto change : std::vector<std::function<void(Keypoint2D&)>>{
           [](Keypoint2D& k) { k.px.x() = 5000.3; },                                               // beyond ±4096 px
           [](Keypoint2D& k) { k.px.y() = -4200; }, [](Keypoint2D& k) { k.cov << 7e4, 0, 0, 1; },  // beyond float16
           [](Keypoint2D& k) { k.cov << 1, 1 - 1e-6, 1 - 1e-6, 1; },  // would stop being positive definite
           [](Keypoint2D& k) { k.depth = 70.0; },                     // beyond 65.535 m
           [](Keypoint2D& k) { k.depth = 0.0002; },                   // would round to "none"
           [](Keypoint2D& k) { k.conf = 1.5; }}) {                    // outside [0, 1]
    const std::size_t n = bytes_with(change);
    EXPECT_NEAR(static_cast<double>(n), static_cast<double>(quantised + one_float_person),
                32.0);  // + its own vtable, padding
  }
}

TEST(Codec, FeedbackQuantisedRecordBoundsAndFallback) {
  Feedback f;
  f.camera_id = "cam_03";
  f.sensor_stamp = 42;
  f.predicted_delay = 0.05;
  for (int p = 0; p < 2; ++p) {
    FeedbackPerson fp;
    fp.track_id = 7 + p;
    for (int j = 0; j < kNumJoints; j += 2) {
      fp.joints[j].px = {10.3 + 41.7 * j, 470.9 - 13.1 * j};
      fp.joints[j].score = 0.05 * j;
      fp.joints[j].occluded = j % 3 == 0;
      fp.joints[j].cov << 9 + j, 1.5, 1.5, 16;
    }
    fp.box = {1, 2, 300, 400};
    f.persons.push_back(fp);
  }
  f.persons[1].joints[4].px.x() = -9000;  // a prediction far outside the image: that person goes as floats
  const Feedback g = round_trip(f);
  ASSERT_EQ(g.persons.size(), 2u);
  for (int j = 0; j < kNumJoints; ++j) {
    const FeedbackJoint &a = f.persons[0].joints[j], &b = g.persons[0].joints[j];
    EXPECT_EQ(a.valid(), b.valid()) << j;
    EXPECT_LE((a.px - b.px).cwiseAbs().maxCoeff(), 1.0 / 16 + 1e-9);
    EXPECT_LE(std::abs(a.score - b.score), 0.5 / 255 + 1e-9);
    EXPECT_LE((a.cov - b.cov).cwiseAbs().maxCoeff(), a.cov.cwiseAbs().maxCoeff() * 0x1p-11 + 1e-9);
    EXPECT_EQ(a.occluded, b.occluded);
  }
  EXPECT_NEAR(g.persons[1].joints[4].px.x(), -9000, 1e-3);
  EXPECT_NEAR(g.persons[1].joints[6].px.x(), f.persons[1].joints[6].px.x(), 1e-4);  // float, not 1/8 px
  EXPECT_LT(encode(f).size(), encode(f, {}, float_records()).size());
  const Feedback h = round_trip(f, {}, float_records());
  EXPECT_NEAR(h.persons[0].joints[2].px.x(), f.persons[0].joints[2].px.x(), 1e-4);
}

// Malformed-but-verifiable quantised records are rejected with the reason.
TEST(Codec, MalformedQuantisedRecordsAreRejected) {
  auto pose = [](std::uint16_t cxx, std::uint8_t flags, bool both) {
    flatbuffers::FlatBufferBuilder b;
    std::vector<fb::Keypoint25DQ> q{fb::Keypoint25DQ(80, 80, cxx, 0, 0x3c00, 2500, 150, 200, flags)};
    std::vector<fb::Keypoint25D> k{fb::Keypoint25D(10, 10, 0.8f, 1, 0, 1, 2.5f, 0.15f, false)};
    auto qv = b.CreateVectorOfStructs(q);
    auto kv = b.CreateVectorOfStructs(k);
    fb::Person25DBuilder pb(b);
    pb.add_keypoints_q(qv);
    if (both) pb.add_keypoints(kv);
    auto person = pb.Finish();
    auto persons = b.CreateVector(std::vector{person});
    auto list = fb::CreatePose25DList(b, b.CreateString("cam_00"), 1, -1.f, persons);
    fb::FinishEnvelopeBuffer(b, fb::CreateEnvelope(b, 0, 0, fb::Body_Pose25DList, list.Union()));
    std::string why;
    const auto m = decode(std::span(b.GetBufferPointer(), b.GetSize()), &why);
    return m ? std::string() : why;
  };
  EXPECT_EQ(pose(0x3c00, 1, false), "");                                    // the valid reference: cov 1 px², occluded
  EXPECT_NE(pose(0x7c00, 0, false).find("non-finite"), std::string::npos);  // +inf
  EXPECT_NE(pose(0x7e00, 0, false).find("non-finite"), std::string::npos);  // NaN
  EXPECT_NE(pose(0x3c00, 2, false).find("flag"), std::string::npos);
  EXPECT_NE(pose(0x3c00, 0, true).find("both"), std::string::npos);
}

SemanticCloud random_cloud_for_restamp() {
  SemanticCloud c;
  c.sensor_id = "cam_04";
  c.stamp = 1;
  for (int i = 0; i < 50; ++i) c.push_back_label({0.1f * i, 1.f, 2.f}, i % 16, 0.8f);
  return c;
}

// A prepared buffer re-stamped in place decodes exactly like a fresh encoding with that header and stamp.
TEST(Codec, RestampRewritesHeaderStampAndDelayInPlace) {
  PoseView v = sample_view();
  Bytes prepared = encode_restampable(v);
  ASSERT_TRUE(restamp(prepared, Header{0, 0}, 0));  // defaults are stored: zeros can be rewritten too
  ASSERT_TRUE(restamp(prepared, Header{17, 5'000}, 987'654'321, 0.031));
  v.stamp = 987'654'321;
  v.feedback_delay = 0.031;
  const auto a = decode(prepared), b = decode(encode(v, Header{17, 5'000}));
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->header.seq, 17u);
  EXPECT_EQ(a->header.sent, 5'000);
  const auto &x = std::get<PoseView>(a->body), &y = std::get<PoseView>(b->body);
  EXPECT_EQ(x.stamp, 987'654'321);
  EXPECT_EQ(x.feedback_delay, y.feedback_delay);
  ASSERT_EQ(x.persons.size(), y.persons.size());
  for (std::size_t p = 0; p < x.persons.size(); ++p)
    for (int j = 0; j < kNumJoints; ++j) EXPECT_EQ(x.persons[p].keypoints[j].px, y.persons[p].keypoints[j].px);

  SemanticCloud c = random_cloud_for_restamp();
  Bytes cb = encode_restampable(c);
  ASSERT_TRUE(restamp(cb, Header{3, 4}, 55));
  EXPECT_FALSE(restamp(cb, Header{3, 4}, 55, 0.01));  // a delay only belongs to pose lists
  const auto m = decode(cb);
  ASSERT_TRUE(m);
  EXPECT_EQ(std::get<SemanticCloud>(m->body).stamp, 55);
  EXPECT_EQ(std::get<SemanticCloud>(m->body).size(), c.size());

  // A plain encoding leaves default-valued fields out: refused, bytes untouched. So is garbage.
  Bytes plain = encode(sample_view());
  const Bytes before = plain;
  EXPECT_FALSE(restamp(plain, Header{1, 1}, 1));
  EXPECT_EQ(plain, before);
  Bytes junk(64, 0xab);
  EXPECT_FALSE(restamp(junk, Header{1, 1}, 1));
}

SemanticCloud random_cloud(int n, std::uint32_t seed) {
  SemanticCloud c;
  c.sensor_id = "cam_02";
  c.stamp = 77;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-6.f, 6.f), pr(0.f, 1.f);
  for (int i = 0; i < n; ++i) {
    std::vector<float> row(c.num_classes);
    float sum = 0;
    for (auto& x : row) sum += (x = pr(rng));
    for (auto& x : row) x /= sum;
    c.push_back({u(rng), u(rng), std::abs(u(rng))}, row);
  }
  return c;
}

TEST(Codec, CloudAllClassesQuantisationBoundsAndSize) {
  const SemanticCloud c = random_cloud(1000, 3);
  CodecOptions all;
  all.cloud_top_k = c.num_classes;
  const Bytes b = encode(c, {}, all);
  EXPECT_EQ(cloud_bytes_per_point(16, 16), 22);
  EXPECT_LE(b.size(), 22u * 1000 + 128);  // 3 × int16 + 16 × uint8 per point, plus the header
  const SemanticCloud out = std::get<SemanticCloud>(decode(b)->body);
  ASSERT_TRUE(out.consistent());
  ASSERT_EQ(out.size(), c.size());
  EXPECT_EQ(out.sensor_id, c.sensor_id);
  for (std::size_t i = 0; i < c.size(); ++i) {
    EXPECT_LE((out.points[i] - c.points[i]).cwiseAbs().maxCoeff(), 0.0005f + 1e-6f);  // half a 1 mm step
    for (int k = 0; k < c.num_classes; ++k) {
      const float p = c.class_probs(i)[k], q = out.class_probs(i)[k];
      EXPECT_EQ(q, quantised_prob(p));
      EXPECT_LE(std::abs(q - p), 0.5f / 255.f + 1e-6f);
      EXPECT_GT(q, 0.f);  // never 0: log fusion stays finite
    }
  }
}

TEST(Codec, CloudTopKKeepsTheLeadingClassesAndTheMass) {
  const SemanticCloud c = random_cloud(500, 5);
  const Bytes b = encode(c);  // default top 3
  EXPECT_EQ(cloud_bytes_per_point(16, 3), 12);
  EXPECT_LE(b.size(), 12u * 500 + 128);
  const SemanticCloud out = std::get<SemanticCloud>(decode(b)->body);
  ASSERT_TRUE(out.consistent());
  for (std::size_t i = 0; i < c.size(); ++i) {
    const auto in_row = c.class_probs(i), out_row = out.class_probs(i);
    std::vector<int> order(c.num_classes);
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](int x, int y) { return in_row[x] > in_row[y]; });
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(out_row[order[j]], in_row[order[j]], 0.5f / 255.f + 1e-6f);
    // argmax survives, and the row still sums to ≈ 1 (the remainder spread over the other 13 classes)
    EXPECT_GE(out_row[order[0]] + 1e-6f, *std::max_element(out_row.begin(), out_row.end()));  // (ties after rounding)
    EXPECT_NEAR(std::accumulate(out_row.begin(), out_row.end(), 0.f), 1.f, 0.03f);
    for (int j = 3; j < c.num_classes; ++j) EXPECT_LE(out_row[order[j]], out_row[order[2]] + 1e-6f);
  }
}

TEST(Codec, CloudFarPointsGrowTheStepInsteadOfWrapping) {
  SemanticCloud c;
  c.push_back_label({100.f, -50.f, 3.f}, 2, 0.9f);
  c.push_back_label({0.01f, 0.f, 0.f}, 3, 0.9f);
  const SemanticCloud out = round_trip(c);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_NEAR(out.points[0].x(), 100.f, 0.01f);
  EXPECT_NEAR(out.points[0].y(), -50.f, 0.01f);
}

TEST(Codec, FeedbackPersonsMapRoundTrip) {
  Feedback f;
  f.camera_id = "cam_01";
  f.sensor_stamp = 5'000'000'001;
  f.predicted_delay = 0.07;
  FeedbackPerson fp;
  fp.track_id = 4;
  fp.joints[2].px = {320.5, 240.25};
  fp.joints[2].score = 0.8;
  fp.joints[2].occluded = true;
  fp.joints[2].cov << 9, 1, 1, 16;
  fp.box = {1, 2, 3, 4};
  f.persons.push_back(fp);
  const Feedback g = round_trip(f);
  EXPECT_EQ(g.camera_id, f.camera_id);
  EXPECT_EQ(g.sensor_stamp, f.sensor_stamp);
  EXPECT_NEAR(g.predicted_delay, 0.07, 1e-7);
  ASSERT_EQ(g.persons.size(), 1u);
  EXPECT_EQ(g.persons[0].track_id, 4);
  EXPECT_TRUE(g.persons[0].joints[2].occluded);
  EXPECT_FALSE(g.persons[0].joints[3].valid());
  EXPECT_NEAR((g.persons[0].joints[2].cov - fp.joints[2].cov).norm(), 0, 1e-6);
  EXPECT_TRUE(g.persons[0].box.isApprox(fp.box));

  Persons3D ps;
  ps.stamp = 9;
  Person3D p;
  p.id = 3;
  p.views = 5;
  p.score = 0.9;
  p.joints[0].pos = {1.5, -2.25, 1.7};
  p.joints[0].conf = 0.9;
  p.joints[0].carried = true;
  p.joints[0].cov << 1e-4, 2e-5, 3e-5, 2e-5, 2e-4, 4e-5, 3e-5, 4e-5, 3e-4;
  ps.persons.push_back(p);
  const Persons3D qs = round_trip(ps);
  ASSERT_EQ(qs.persons.size(), 1u);
  EXPECT_EQ(qs.persons[0].id, 3);
  EXPECT_EQ(qs.persons[0].views, 5);
  EXPECT_NEAR((qs.persons[0].joints[0].pos - p.joints[0].pos).norm(), 0, 1e-6);
  EXPECT_NEAR((qs.persons[0].joints[0].cov - p.joints[0].cov).norm(), 0, 1e-9);
  EXPECT_TRUE(qs.persons[0].joints[0].carried);
  EXPECT_FALSE(qs.persons[0].joints[1].valid());

  map::MapUpdate m;
  m.stamp = 11;
  m.voxels.push_back({123456789ull, {0.05f, 1.05f, 2.05f}, 5, 0.8f, true});
  m.changed = m.voxels;
  m.removed = {1, 2, 3};
  const map::MapUpdate n = round_trip(m);
  ASSERT_EQ(n.voxels.size(), 1u);
  EXPECT_EQ(n.voxels[0].key, 123456789ull);
  EXPECT_EQ(n.voxels[0].cls, 5);
  EXPECT_TRUE(n.voxels[0].prior);
  EXPECT_FLOAT_EQ(n.voxels[0].prob, 0.8f);
  EXPECT_EQ(n.changed.size(), 1u);
  EXPECT_EQ(n.removed, (std::vector<map::VoxelKey>{1, 2, 3}));
}

TEST(Codec, VerifierRejectsEveryTruncation) {
  for (const CodecOptions& o : {CodecOptions{}, float_records()}) {
    const Bytes b = encode(sample_view(), {}, o);
    for (std::size_t n = 0; n < b.size(); ++n) {
      std::string why;
      EXPECT_FALSE(decode(std::span(b.data(), n), &why)) << "truncated to " << n << " of " << b.size();
      EXPECT_FALSE(why.empty());
    }
  }
}

class GarbledBuffers : public ::testing::TestWithParam<bool> {};

TEST_P(GarbledBuffers, NeverCrashAndAreMostlyRejected) {
  CodecOptions o;
  o.quantise_joints = GetParam();
  const Bytes good = encode(sample_view(), {}, o);
  std::mt19937 rng(11);
  int rejected = 0;
  const int trials = 2000;
  for (int t = 0; t < trials; ++t) {
    Bytes b = good;
    const int flips = 1 + static_cast<int>(rng() % 8);
    for (int i = 0; i < flips; ++i) b[rng() % b.size()] = static_cast<std::uint8_t>(rng());
    auto m = decode(b);  // must not crash, hang or read out of bounds (run under ASan to be sure)
    if (!m) {
      ++rejected;
      continue;
    }
    if (const auto* v = std::get_if<PoseView>(&m->body)) {  // accepted: every number is finite
      for (const auto& p : v->persons)
        for (const auto& k : p.keypoints) {
          ASSERT_TRUE(k.px.allFinite() && std::isfinite(k.conf) && k.cov.allFinite());
        }
    }
  }
  // A flipped byte inside a float payload is still a valid buffer; offsets and sizes are what the
  // verifier guards. Expect a good share rejected, and nothing accepted that breaks the invariants.
  EXPECT_GT(rejected, trials / 20);
  Bytes random(200);
  for (auto& x : random) x = static_cast<std::uint8_t>(rng());
  EXPECT_FALSE(decode(random));
}
INSTANTIATE_TEST_SUITE_P(Codec, GarbledBuffers, ::testing::Values(true, false),
                         [](const auto& i) { return i.param ? "Quantised" : "FloatRecords"; });

TEST(Codec, InconsistentCloudsAreRefusedOnBothSides) {
  SemanticCloud c;
  c.push_back_label({1, 2, 3}, 1, 0.9f);
  c.probs.pop_back();
  EXPECT_THROW(encode(c), std::invalid_argument);
  // A well-formed FlatBuffer whose contents break the cloud's invariants is rejected by decode.
  auto bad = [](int num_classes, int top_k, std::vector<std::uint8_t> probs, std::vector<std::uint8_t> classes) {
    flatbuffers::FlatBufferBuilder b;
    std::vector<fb::Point16> pts{fb::Point16(1, 2, 3)};
    auto id = b.CreateString("cam_00");
    auto p = b.CreateVectorOfStructs(pts);
    auto pr = b.CreateVector(probs);
    auto cl = b.CreateVector(classes);
    auto cloud = fb::CreateSemanticCloud(b, id, 1, num_classes, 0.001f, p, pr, top_k, cl);
    fb::FinishEnvelopeBuffer(b, fb::CreateEnvelope(b, 0, 0, fb::Body_SemanticCloud, cloud.Union()));
    std::string why;
    const bool ok = decode(std::span(b.GetBufferPointer(), b.GetSize()), &why).has_value();
    return ok ? std::string() : why;
  };
  EXPECT_EQ(bad(16, 2, {100, 50}, {3, 4}), "");  // the valid reference
  EXPECT_NE(bad(16, 2, {100}, {3, 4}).find("probs"), std::string::npos);
  EXPECT_NE(bad(16, 2, {100, 50}, {3}).find("classes"), std::string::npos);
  EXPECT_NE(bad(16, 2, {100, 50}, {3, 16}).find("out of range"), std::string::npos);
  EXPECT_NE(bad(16, 2, {100, 50}, {3, 3}).find("twice"), std::string::npos);
  EXPECT_NE(bad(0, 1, {1}, {}).find("num_classes"), std::string::npos);
  EXPECT_NE(bad(16, 17, {1}, {}).find("top_k"), std::string::npos);
}

TEST(Codec, NonFiniteValuesAreRejected) {
  PoseView v = sample_view();
  v.persons[0].keypoints[1].px.x() = std::nan("");
  std::string why;
  EXPECT_FALSE(decode(encode(v), &why));
  EXPECT_NE(why.find("non-finite"), std::string::npos);
}

}  // namespace
}  // namespace edgescene::net
