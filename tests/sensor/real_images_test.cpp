// Acceptance on real images (Debian opencv-doc samples): CenterNet + batched MoveNet + decoding.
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
    std::cerr << "  " << joint_name(j) << " " << p.keypoints[j].px.transpose() << " conf " << p.keypoints[j].conf << "\n";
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
    if (p.keypoints[ankle].valid()) EXPECT_LT(y(knee), y(ankle)) << joint_name(ankle);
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

TEST(RealImages, VtestFrameYieldsAtLeastEightPedestrians) {
  ES_REQUIRE_FILE(video_path, kSamples / "vtest.avi");
  ES_REQUIRE_FILE(det_model, test::model_path("centernet"));
  cv::VideoCapture cap(video_path.string());
  ASSERT_TRUE(cap.isOpened());
  cv::Mat frame;
  for (int i = 0; i <= 100; ++i) ASSERT_TRUE(cap.read(frame)) << "frame " << i;
  CenterNetDetector detector(detector_options());
  const Detections people = persons(detector.detect(to_rgb(frame)));
  std::cerr << "vtest frame 100: " << people.size() << " persons\n";
  EXPECT_GE(people.size(), 8u);
  for (const auto& d : people) {
    EXPECT_GE(d.score, detector.options().score_threshold);
    EXPECT_GT(d.box[3] - d.box[1], d.box[2] - d.box[0]) << "pedestrians are upright";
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
      EXPECT_LT((decode_heatmaps(batched[b]).keypoints[k].px - decode_heatmaps(single[b]).keypoints[k].px).norm(), 1e-3);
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
