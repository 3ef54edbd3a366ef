// The selectable pose models: names, files, input sizes, and MoveNet Thunder agreeing with Lightning on
// a real image (the same joints, a few pixels apart), a model/input-size mismatch failing clearly.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/semantic_classes.hpp"
#include "model_files.hpp"
#include "sensor/centernet_detector.hpp"
#include "sensor/heatmap_decoder.hpp"
#include "sensor/pose_model.hpp"

namespace edgescene::sensor {
namespace {

TEST(PoseModel, NamesFilesAndInputSizes) {
  ASSERT_GE(pose_models().size(), 2u);
  EXPECT_EQ(pose_models().front().name, kLivePoseModel);
  EXPECT_EQ(pose_model_names(), (std::vector<std::string>{"lightning", "thunder"}));
  EXPECT_EQ(find_pose_model("thunder").input_size, 256);
  EXPECT_EQ(find_pose_model("lightning").input_size, 192);
  const MoveNetOptions o = movenet_options("/m", "thunder", {EngineBackend::kOpenCv, 1, false});
  EXPECT_EQ(o.model, "/m/movenet-thunder.onnx");  // OpenCV: the portable file
  EXPECT_EQ(o.input_size, 256);
  EXPECT_EQ(o.engine.threads, 1);
}

TEST(PoseModel, UnknownNameListsTheValidOnes) {
  try {
    find_pose_model("blazepose");
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("blazepose"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("lightning, thunder"), std::string::npos) << e.what();
  }
}

ImageU8 read_rgb(const std::filesystem::path& p) {
  const cv::Mat bgr = cv::imread(p.string());
  ImageU8 img(bgr.cols, bgr.rows, 3);
  cv::Mat view(bgr.rows, bgr.cols, CV_8UC3, img.data.data());
  cv::cvtColor(bgr, view, cv::COLOR_BGR2RGB);
  return img;
}

TEST(PoseModel, ThunderAgreesWithLightningOnARealPerson) {
  ES_REQUIRE_FILE(image_path, std::filesystem::path("/usr/share/doc/opencv-doc/examples/data/messi5.jpg"));
  ES_REQUIRE_FILE(thunder_model, test::model_path("movenet-thunder"));
  ES_REQUIRE_FILE(lightning_model, test::model_path("movenet-lightning"));
  const ImageU8 img = read_rgb(image_path);
  const std::string dir = thunder_model.parent_path().string();
  ES_REQUIRE_FILE(det_model, test::model_path("centernet"));
  CenterNetOptions co;
  co.model = det_model.string();
  Eigen::Vector4d box = Eigen::Vector4d::Zero();  // the player: the tallest person box
  for (const Detection& d : CenterNetDetector(co).detect(img))
    if (d.cls == semantic::kPerson && d.box[3] - d.box[1] > box[3] - box[1]) box = d.box;
  ASSERT_GT(box[3] - box[1], 0.5 * img.height);
  MoveNetPose thunder(movenet_options(dir, "thunder", {}));
  MoveNetPose lightning(movenet_options(dir, "lightning", {}));
  const auto mt = thunder.estimate(img, {box});
  const auto ml = lightning.estimate(img, {box});
  ASSERT_EQ(mt.size(), 1u);
  EXPECT_EQ(mt[0].width, 64);  // 256 / 4
  EXPECT_EQ(ml[0].width, 48);  // 192 / 4
  const Person2D pt = decode_heatmaps(mt[0]), pl = decode_heatmaps(ml[0]);
  EXPECT_GE(pt.num_valid(), 14);
  int both = 0;
  for (int j = 0; j < kCocoJoints; ++j) {
    if (!pt.keypoints[j].valid() || !pl.keypoints[j].valid()) continue;
    ++both;
    // Two networks on a person over half the image tall: the same joint, not a neighbour.
    EXPECT_LT((pt.keypoints[j].px - pl.keypoints[j].px).norm(), 20.0) << joint_name(j);
  }
  EXPECT_GE(both, 12);
}

TEST(PoseModel, InputSizeOfAnotherModelFailsNamingTheFile) {
  ES_REQUIRE_FILE(thunder_model, test::model_path("movenet-thunder"));
  MoveNetOptions o =
      movenet_options(thunder_model.parent_path().string(), "thunder", {EngineBackend::kOnnxRuntime, 1, false});
  if (!onnxruntime_available()) GTEST_SKIP() << "ONNX Runtime not built in";
  o.input_size = 192;  // Lightning's, with Thunder's file
  MoveNetPose pose(o);
  try {
    pose.estimate(ImageU8(320, 240, 3), {{10, 10, 100, 200}});
    FAIL() << "no exception";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("movenet-thunder"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace edgescene::sensor
