// Acceptance on real images (Debian opencv-doc samples): CenterNet + batched MoveNet + decoding, alone
// and through SensorNode (detector frame + keypoint-tracked frames, its person gate).
#include <Eigen/LU>
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "core/semantic_classes.hpp"
#include "model_files.hpp"
#include "sensor/centernet_detector.hpp"
#include "sensor/heatmap_decoder.hpp"
#include "sensor/movenet_pose.hpp"
#include "sensor/sensor_node.hpp"
#include "sensor/sensor_node_options.hpp"

namespace edgescene::sensor {
namespace {

const std::filesystem::path kSamples = "/usr/share/doc/opencv-doc/examples/data";

ImageU8 to_rgb(const cv::Mat& bgr) {
  ImageU8 img(bgr.cols, bgr.rows, 3);
  cv::Mat view(bgr.rows, bgr.cols, CV_8UC3, img.data.data());
  cv::cvtColor(bgr, view, cv::COLOR_BGR2RGB);
  return img;
}

CenterNetOptions detector_options() {
  CenterNetOptions o;
  o.model = test::model_path("centernet").string();
  return o;
}
MoveNetOptions pose_options() {
  MoveNetOptions o;
  o.model = test::model_path("movenet-lightning").string();
  return o;
}

Detections persons(const Detections& all) {
  Detections p;
  for (const auto& d : all)
    if (d.cls == semantic::kPerson) p.push_back(d);
  return p;
}

TEST(RealImages, MessiYieldsThePlayerWithAPlausibleSkeleton) {
  ES_REQUIRE_FILE(image_path, kSamples / "messi5.jpg");
  ES_REQUIRE_FILE(det_model, test::model_path("centernet"));
  ES_REQUIRE_FILE(pose_model, test::model_path("movenet-lightning"));
  const ImageU8 img = to_rgb(cv::imread(image_path.string()));
  CenterNetDetector detector(detector_options());
  const Detections people = persons(detector.detect(img));
  ASSERT_FALSE(people.empty());
  // The player is the largest person box (spectators are small, in the background).
  const Detection player = *std::max_element(people.begin(), people.end(), [](const auto& a, const auto& b) {
    return (a.box[3] - a.box[1]) < (b.box[3] - b.box[1]);
  });
  EXPECT_GT(player.score, 0.5);
  EXPECT_GT(player.box[3] - player.box[1], 0.5 * img.height) << player.box.transpose();
  MoveNetPose pose(pose_options());
  const auto maps = pose.estimate(img, {player.box});
  ASSERT_EQ(maps.size(), 1u);
  const Person2D p = decode_heatmaps(maps[0]);
  std::cerr << "messi: box " << player.box.transpose() << " score " << player.score << ", " << p.num_valid()
            << " valid joints, person score " << p.score << "\n";
  for (int j = 0; j < kCocoJoints; ++j)
    std::cerr << "  " << joint_name(j) << " " << p.keypoints[j].px.transpose() << " conf " << p.keypoints[j].conf
              << "\n";
  EXPECT_GE(p.num_valid(), 14);
  EXPECT_GT(p.score, 0.4);
  auto y = [&](int j) { return p.keypoints[j].px.y(); };
  for (int j : {kNose, kLShoulder, kRShoulder, kLHip, kRHip, kLKnee, kRKnee})
    ASSERT_TRUE(p.keypoints[j].valid()) << joint_name(j);
  ASSERT_TRUE(p.keypoints[kLAnkle].valid() || p.keypoints[kRAnkle].valid());  // one foot is behind the ball
  // Anatomical order in the image (y down): head above shoulders above hips above knees above ankles.
  EXPECT_LT(y(kNose), std::min(y(kLShoulder), y(kRShoulder)));
  EXPECT_LT(std::max(y(kLShoulder), y(kRShoulder)), std::min(y(kLHip), y(kRHip)));
  EXPECT_LT(std::max(y(kLHip), y(kRHip)), std::min(y(kLKnee), y(kRKnee)) + 5);
  for (auto [knee, ankle] : {std::pair{kLKnee, kLAnkle}, {kRKnee, kRAnkle}})
    if (p.keypoints[ankle].valid()) {
      EXPECT_LT(y(knee), y(ankle)) << joint_name(ankle);
    }
  // Limb lengths plausible relative to the torso (shoulder-centre to hip-centre).
  const Eigen::Vector2d sh = 0.5 * (p.keypoints[kLShoulder].px + p.keypoints[kRShoulder].px);
  const Eigen::Vector2d hip = 0.5 * (p.keypoints[kLHip].px + p.keypoints[kRHip].px);
  const double torso = (sh - hip).norm();
  EXPECT_GT(torso, 0.15 * (player.box[3] - player.box[1]));
  for (auto [a, b] : {std::pair{kLHip, kLKnee}, {kRHip, kRKnee}, {kLKnee, kLAnkle}, {kRKnee, kRAnkle}}) {
    if (!p.keypoints[a].valid() || !p.keypoints[b].valid()) continue;
    const double len = (p.keypoints[a].px - p.keypoints[b].px).norm();
    EXPECT_GT(len, 0.3 * torso) << joint_name(a) << "-" << joint_name(b);
    EXPECT_LT(len, 1.6 * torso) << joint_name(a) << "-" << joint_name(b);
  }
  // Every joint inside the (enlarged) player box; covariances positive definite and a few px wide.
  const Eigen::Vector4d crop = square_crop(player.box, 1.25);
  for (int j = 0; j < kCocoJoints; ++j) {
    if (!p.keypoints[j].valid()) continue;
    EXPECT_GE(p.keypoints[j].px.x(), crop[0]);
    EXPECT_LE(p.keypoints[j].px.x(), crop[2]);
    EXPECT_GT(p.keypoints[j].cov.determinant(), 0);
    EXPECT_LT(std::sqrt(p.keypoints[j].cov.trace()), 0.2 * (crop[2] - crop[0])) << joint_name(j);
  }
}

/// Frames first..last of vtest.avi (768 × 576, 10 fps).
std::vector<cv::Mat> vtest_frames(const std::filesystem::path& path, int first, int last) {
  cv::VideoCapture cap(path.string());
  std::vector<cv::Mat> frames;
  cv::Mat m;
  for (int i = 0; i <= last && cap.read(m); ++i)
    if (i >= first) frames.push_back(m.clone());
  return frames;
}

// Frame 700 shows 8 walking pedestrians (checked by eye on the overlay), a bin, two cones and a rock.
TEST(RealImages, VtestDetectorFindsThePedestrians) {
  ES_REQUIRE_FILE(video_path, kSamples / "vtest.avi");
  ES_REQUIRE_FILE(det_model, test::model_path("centernet"));
  const auto frames = vtest_frames(video_path, 700, 700);
  ASSERT_EQ(frames.size(), 1u);
  CenterNetDetector detector(detector_options());
  const Detections people = persons(detector.detect(to_rgb(frames[0])));
  std::cerr << "vtest frame 700: " << people.size() << " person boxes\n";
  // 8 pedestrians + 2 false positives (bin, cone) at score ≥ 0.3; SensorNode's pose gate drops those.
  EXPECT_GE(people.size(), 8u);
  for (const auto& d : people) {
    EXPECT_GE(d.score, detector.options().score_threshold);
    EXPECT_GT(d.box[3] - d.box[1], d.box[2] - d.box[0]) << "pedestrians are upright";
  }
}

// Through the node, as `edgescene sensor --input vtest.avi --skip 700` runs it: the detector frame and
// three keypoint-tracked frames after it.
TEST(RealImages, VtestThroughSensorNodeYieldsAtLeastEightPedestrians) {
  ES_REQUIRE_FILE(video_path, kSamples / "vtest.avi");
  ES_REQUIRE_FILE(det_model, test::model_path("centernet"));
  ES_REQUIRE_FILE(pose_model, test::model_path("movenet-lightning"));
  const auto frames = vtest_frames(video_path, 700, 703);
  ASSERT_EQ(frames.size(), 4u);
  Eigen::Matrix3d K;
  K << 768, 0, 384, 0, 768, 288, 0, 0, 1;
  SensorModels models;
  models.detector = std::make_unique<CenterNetDetector>(detector_options());
  models.pose = std::make_unique<MoveNetPose>(pose_options());
  const SensorNodeOptions options;
  SensorNode node(Camera("vtest", CameraKind::kRgb, {768, 576}, K, {}, Eigen::Isometry3d::Identity()), options,
                  std::move(models));
  for (std::size_t i = 0; i < frames.size(); ++i) {
    SensorFrame f;
    f.camera_id = "vtest";
    f.stamp = Stamp(700 + i) * 100'000'000;  // 10 fps
    f.rgb = to_rgb(frames[i]);
    const SensorOutput out = node.process(f);
    const auto& ps = out.poses.persons;
    std::cerr << "vtest frame " << 700 + i << " through SensorNode: " << ps.size() << " persons\n";
    for (const Person2D& p : ps) {
      EXPECT_GE(p.num_valid(), options.tracking.min_valid_joints);
      EXPECT_GT(p.score, options.tracking.min_person_score);
    }
    if (i == 0) {  // the detector frame
      EXPECT_GE(ps.size(), 8u);
      for (const Person2D& p : ps) EXPECT_GT(p.box[3] - p.box[1], p.box[2] - p.box[0]) << "upright skeletons";
    } else {  // crops from the previous frame's keypoints; one walker passes behind a sign
      EXPECT_GE(ps.size(), 7u) << "frame " << 700 + i;
    }
  }
}

TEST(RealImages, BatchedCropsEqualOneByOne) {
  ES_REQUIRE_FILE(image_path, kSamples / "messi5.jpg");
  ES_REQUIRE_FILE(pose_model, test::model_path("movenet-lightning"));
  const ImageU8 img = to_rgb(cv::imread(image_path.string()));
  MoveNetPose pose(pose_options());
  const std::vector<Eigen::Vector4d> boxes{{200, 20, 330, 340}, {10, 10, 100, 200}, {400, 50, 540, 330}};
  const auto batched = pose.estimate(img, boxes), single = pose.estimate_one_by_one(img, boxes);
  ASSERT_EQ(batched.size(), 3u);
  for (std::size_t b = 0; b < 3; ++b) {
    EXPECT_EQ(batched[b].box, boxes[b]);
    for (int k = 0; k < kCocoJoints; ++k)
      EXPECT_LT((decode_heatmaps(batched[b]).keypoints[k].px - decode_heatmaps(single[b]).keypoints[k].px).norm(),
                1e-3);
  }
}

TEST(RealImages, SplitCropsEqualOneSessionWithIntraOpThreads) {
  // MoveNetOptions::split_batch: 6 crops over two one-thread sessions give the keypoints of one
  // two-thread session, crop for crop and in order.
  ES_REQUIRE_FILE(image_path, kSamples / "messi5.jpg");
  ES_REQUIRE_FILE(pose_model, test::model_path("movenet-lightning"));
  const ImageU8 img = to_rgb(cv::imread(image_path.string()));
  MoveNetOptions so = pose_options(), io = pose_options();
  so.engine.threads = io.engine.threads = 2;
  so.split_batch = true;
  io.split_batch = false;
  MoveNetPose split(so), intra(io);
  std::vector<Eigen::Vector4d> boxes;
  for (int i = 0; i < 6; ++i) boxes.emplace_back(20 + 90 * i, 10 + 15 * i, 150 + 90 * i, 330);
  const auto a = split.estimate(img, boxes), b = intra.estimate(img, boxes);
  ASSERT_EQ(a.size(), 6u);
  ASSERT_EQ(b.size(), 6u);
  for (std::size_t c = 0; c < 6; ++c) {
    EXPECT_EQ(a[c].box, boxes[c]);
    const auto ka = decode_heatmaps(a[c]).keypoints, kb = decode_heatmaps(b[c]).keypoints;
    for (int k = 0; k < kCocoJoints; ++k) {
      EXPECT_LT((ka[k].px - kb[k].px).norm(), 1e-3) << "crop " << c << " joint " << k;
      EXPECT_NEAR(ka[k].conf, kb[k].conf, 1e-4);
    }
  }
}

TEST(RealImages, BadInput) {
  MoveNetOptions missing;
  missing.model = "/nonexistent/movenet.onnx";
  EXPECT_THROW(MoveNetPose{missing}, std::runtime_error);
  CenterNetOptions missing_det;
  missing_det.model = "/nonexistent/centernet.onnx";
  EXPECT_THROW(CenterNetDetector{missing_det}, std::runtime_error);
  ES_REQUIRE_FILE(det_model, test::model_path("centernet"));
  ES_REQUIRE_FILE(pose_model, test::model_path("movenet-lightning"));
  CenterNetDetector detector(detector_options());
  MoveNetPose pose(pose_options());
  EXPECT_THROW(detector.detect(ImageU8{}), std::invalid_argument);
  EXPECT_THROW(pose.estimate(ImageU8{}, {{0, 0, 10, 10}}), std::invalid_argument);
  EXPECT_THROW(detector.detect(ImageU8(10, 10, 1)), std::invalid_argument);  // not RGB
  EXPECT_TRUE(pose.estimate(ImageU8(64, 64, 3), {}).empty());
  // A plain black image: no detections, and a crop of it decodes to nothing confident.
  EXPECT_TRUE(persons(detector.detect(ImageU8(320, 240, 3))).empty());
}

}  // namespace
}  // namespace edgescene::sensor
