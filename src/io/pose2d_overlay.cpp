#include "io/pose2d_overlay.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <stdexcept>

#include "core/skeleton.hpp"

namespace edgescene::io {
namespace {

constexpr std::pair<int, int> kLimbs[] = {
    {kNose, kLEye},           {kNose, kREye},        {kLEye, kLEar},      {kREye, kREar},
    {kLShoulder, kRShoulder}, {kLShoulder, kLElbow}, {kLElbow, kLWrist},  {kRShoulder, kRElbow},
    {kRElbow, kRWrist},       {kLShoulder, kLHip},   {kRShoulder, kRHip}, {kLHip, kRHip},
    {kLHip, kLKnee},          {kLKnee, kLAnkle},     {kRHip, kRKnee},     {kRKnee, kRAnkle}};

cv::Scalar joint_colour(int j) {  // hue around the colour wheel by joint index (BGR)
  cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar(j * 170 / kNumCocoJoints, 255, 255)), bgr;
  cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
  const auto c = bgr.at<cv::Vec3b>(0, 0);
  return {double(c[0]), double(c[1]), double(c[2])};
}

}  // namespace

void write_pose_overlay(const ImageU8& rgb, const PoseView& view, const std::filesystem::path& png) {
  const cv::Mat src(rgb.height, rgb.width, CV_8UC3, const_cast<std::uint8_t*>(rgb.data.data()));
  cv::Mat img;
  cv::cvtColor(src, img, cv::COLOR_RGB2BGR);
  const cv::Scalar orange(0, 140, 255);
  for (const Person2D& p : view.persons) {
    cv::rectangle(img, cv::Point2d(p.box[0], p.box[1]), cv::Point2d(p.box[2], p.box[3]), cv::Scalar(255, 255, 255), 1);
    for (auto [a, b] : kLimbs) {
      const auto &ka = p.keypoints[a], &kb = p.keypoints[b];
      if ((ka.valid() || ka.occluded) && (kb.valid() || kb.occluded))
        cv::line(img, cv::Point2d(ka.px.x(), ka.px.y()), cv::Point2d(kb.px.x(), kb.px.y()), joint_colour(b), 2,
                 cv::LINE_AA);
    }
    for (int j = 0; j < kNumCocoJoints; ++j) {
      const auto& k = p.keypoints[j];
      if (!k.valid() && !k.occluded) continue;
      cv::circle(img, cv::Point2d(k.px.x(), k.px.y()), 4, k.occluded ? orange : joint_colour(j), cv::FILLED,
                 cv::LINE_AA);
    }
  }
  if (!cv::imwrite(png.string(), img)) throw std::runtime_error("cannot write " + png.string());
}

}  // namespace edgescene::io
