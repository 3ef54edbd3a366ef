#include "eval/datasets/tum_rgbd.hpp"
#include "test_data.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

namespace edgescene::eval {
namespace {

namespace fs = std::filesystem;

fs::path make_dir(const std::string& name) {
  const fs::path d = ::edgescene::test::binary_dir() / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(TumRgbd, AssociatesByNearestStampAndInterpolatesTheGroundTruth) {
  const fs::path d = make_dir("test_tum_assoc");
  std::ofstream(d / "rgb.txt")
      << "# color images\n# file: 'x.bag'\n# timestamp filename\n"
         "10.000 rgb/10.000.png\n10.033 rgb/10.033.png\n\n10.066 rgb/10.066.png\n10.100 rgb/10.100.png\n";
  // Out of order on purpose; 10.100 has no depth within 20 ms (nearest 10.140, 10.061).
  std::ofstream(d / "depth.txt") << "10.040 depth/a.png\n10.004 depth/b.png\n10.140 depth/c.png\n10.061 depth/d.png\n";
  // Identity at 9.99, 0.6 m along x and 90° about z at 10.05; then a 0.2 s gap to 10.25.
  const double s = std::sqrt(0.5);
  std::ofstream(d / "groundtruth.txt") << "# timestamp tx ty tz qx qy qz qw\n9.99 0 0 0 0 0 0 1\n10.05 0.6 0 0 0 0 "
                                       << s << " " << s << "\n10.25 0.6 1 0 0 0 " << s << " " << s << "\n";
  const TumSequence t = open_tum_rgbd(d);
  ASSERT_EQ(t.frames.size(), 3u);
  EXPECT_EQ(t.unmatched_rgb, 1u);
  EXPECT_EQ(t.frames[0].depth, d / "depth/b.png");  // 10.000 → 10.004
  EXPECT_EQ(t.frames[1].depth, d / "depth/a.png");  // 10.033 → 10.040
  EXPECT_EQ(t.frames[2].depth, d / "depth/d.png");  // 10.066 → 10.061
  EXPECT_EQ(t.frames[1].rgb, d / "rgb/10.033.png");
  EXPECT_DOUBLE_EQ(t.frames[1].stamp, 10.033);
  // 10.033 lies 0.043 / 0.06 of the way from 9.99 to 10.05.
  ASSERT_TRUE(t.frames[1].T_world_camera);
  const double w = 0.043 / 0.06;
  EXPECT_NEAR(t.frames[1].T_world_camera->translation().x(), 0.6 * w, 1e-9);
  EXPECT_NEAR(Eigen::AngleAxisd(t.frames[1].T_world_camera->linear()).angle(), w * M_PI / 2, 1e-9);
  // 10.066 falls in the 0.2 s gap (> max_pose_gap 0.1 s): no pose.
  EXPECT_FALSE(t.frames[2].T_world_camera);
  EXPECT_DOUBLE_EQ(t.intrinsics.fx, 525.0);  // TUM's default calibration
  EXPECT_DOUBLE_EQ(t.intrinsics.depth_scale, 1.0 / 5000.0);
  // Not every frame has a pose: the slambook view has depth files but no poses.
  const RgbdSequence r = as_rgbd_sequence(t);
  EXPECT_EQ(r.depth_files.size(), 3u);
  EXPECT_TRUE(r.T_world_camera.empty());
  EXPECT_TRUE(is_tum_rgbd(d));
  EXPECT_FALSE(is_tum_rgbd(d / "nothing"));
}

TEST(TumRgbd, MalformedListsNameTheFileAndLine) {
  const fs::path d = make_dir("test_tum_bad");
  std::ofstream(d / "rgb.txt") << "# header\n1.0 rgb/1.png\nnot-a-stamp rgb/2.png\n";
  std::ofstream(d / "depth.txt") << "1.0 depth/1.png\n";
  try {
    open_tum_rgbd(d);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("rgb.txt:3"), std::string::npos) << e.what();
  }
  std::ofstream(d / "rgb.txt") << "1.0 rgb/1.png\n";
  std::ofstream(d / "groundtruth.txt") << "1.0 0 0 0 0 0 0 2\n";  // not a unit quaternion
  try {
    open_tum_rgbd(d);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("groundtruth.txt:1"), std::string::npos) << e.what();
  }
  fs::remove(d / "depth.txt");
  EXPECT_FALSE(is_tum_rgbd(d));
  EXPECT_THROW(open_tum_rgbd(d), std::runtime_error);
}

}  // namespace
}  // namespace edgescene::eval
