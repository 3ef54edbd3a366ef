#include "io/skeleton_overlay.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <stdexcept>
#include <string>

#include "core/skeleton.hpp"

namespace edgescene::io {

namespace {

constexpr std::pair<int, int> kLimbs[] = {
    {kNose, kLEye},      {kNose, kREye},      {kLEye, kLEar},        {kREye, kREar},     {kNose, kNeck},
    {kNeck, kLShoulder}, {kNeck, kRShoulder}, {kLShoulder, kLElbow}, {kLElbow, kLWrist}, {kRShoulder, kRElbow},
    {kRElbow, kRWrist},  {kNeck, kMidHip},    {kMidHip, kLHip},      {kMidHip, kRHip},   {kLHip, kLKnee},
    {kLKnee, kLAnkle},   {kRHip, kRKnee},     {kRKnee, kRAnkle}};

cv::Scalar track_colour(int id) {  // well-separated hues by id (BGR)
  cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar((id * 47) % 180, 230, 255)), bgr;
  cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
  const auto c = bgr.at<cv::Vec3b>(0, 0);
  return {double(c[0]), double(c[1]), double(c[2])};
}

cv::Point2d pt(const Eigen::Vector2d& p) { return {p.x(), p.y()}; }

}  // namespace

void write_skeleton_overlay(const std::filesystem::path& path, const ImageU8& rgb, const Camera& camera,
                            const std::vector<Person3D>& fused, const PoseView& detections) {
  cv::Mat img;
  cv::cvtColor(cv::Mat(rgb.height, rgb.width, CV_8UC3, const_cast<std::uint8_t*>(rgb.data.data())), img,
               cv::COLOR_RGB2BGR);
  const cv::Scalar grey(190, 190, 190);
  for (const Person2D& p : detections.persons)
    for (auto [a, b] : kLimbs)
      if (p.keypoints[a].valid() && p.keypoints[b].valid() && !p.keypoints[a].occluded && !p.keypoints[b].occluded)
        cv::line(img, pt(p.keypoints[a].px), pt(p.keypoints[b].px), grey, 1, cv::LINE_AA);
  for (const Person3D& p : fused) {
    std::array<std::optional<Eigen::Vector2d>, kNumJoints> px;
    for (int j = 0; j < kNumJoints; ++j)
      if (p.joints[j].valid()) px[j] = camera.project(p.joints[j].pos);
    const cv::Scalar c = track_colour(p.id);
    for (auto [a, b] : kLimbs)
      if (px[a] && px[b]) cv::line(img, pt(*px[a]), pt(*px[b]), c, 4, cv::LINE_AA);
    for (int j = 0; j < kNumJoints; ++j)
      if (px[j]) cv::circle(img, pt(*px[j]), 6, c, cv::FILLED, cv::LINE_AA);
    const auto& label_at = px[kNose] ? px[kNose] : px[kNeck];
    std::string label = "P";  // appended, not "P" + …: GCC 12 warns (-Wrestrict) on that here
    label += std::to_string(p.id);
    if (label_at)
      cv::putText(img, label, pt(*label_at + Eigen::Vector2d(10, -20)), cv::FONT_HERSHEY_SIMPLEX, 1.4, c, 3,
                  cv::LINE_AA);
  }
  if (!cv::imwrite(path.string(), img)) throw std::runtime_error(path.string() + ": cannot write PNG");
}

}  // namespace edgescene::io
