// Video reading: the real recordings' frames and their own frame times; clear errors for missing,
// corrupt and truncated files.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "io/video_reader.hpp"
#include "test_data.hpp"

namespace edgescene::io {
namespace {

namespace fs = std::filesystem;

std::string error_of(const fs::path& p) {
  try {
    VideoReader r(p);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(VideoReader, ReadsTheRecordingWithItsFrameTimes) {
  ES_REQUIRE_DATA(video, "pose2sim-video/videos/cam01.mp4");
  VideoReader r(video);
  EXPECT_EQ(r.width(), 1088);
  EXPECT_EQ(r.height(), 1920);
  EXPECT_NEAR(r.fps(), 60, 1e-6);
  VideoFrame f;
  Stamp last = -1;
  long n = 0;
  while (r.read(f)) {
    EXPECT_EQ(f.index, n);
    EXPECT_EQ(f.rgb.width, 1088);
    EXPECT_EQ(f.rgb.height, 1920);
    ASSERT_TRUE(f.rgb.consistent());
    EXPECT_GT(f.stamp, last);
    // 60 fps: frame k at k / 60 s (the container's time base rounds to well under a millisecond).
    EXPECT_NEAR(to_seconds(f.stamp), n / 60.0, 1e-3) << n;
    last = f.stamp;
    ++n;
  }
  EXPECT_EQ(n, 100);
  EXPECT_EQ(r.frames_read(), 100);
  EXPECT_FALSE(r.read(f));  // stays at the end
}

TEST(VideoReader, ClearErrors) {
  EXPECT_NE(error_of("/nonexistent/cam01.mp4").find("/nonexistent/cam01.mp4: cannot open video (missing"),
            std::string::npos);
  const fs::path dir = fs::temp_directory_path() / ("es_video_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "garbage.mp4") << std::string(4096, 'x');
  EXPECT_NE(error_of(dir / "garbage.mp4").find("cannot open video"), std::string::npos);
  EXPECT_NE(error_of(dir).find("not a file"), std::string::npos);
  fs::remove_all(dir);
  EXPECT_TRUE(is_video_file("a/B.MP4"));
  EXPECT_TRUE(is_video_file("x.mkv"));
  EXPECT_FALSE(is_video_file("x.txt"));
}

TEST(VideoReader, TruncatedRecordingIsAnError) {
  ES_REQUIRE_DATA(video, "pose2sim-video/videos/cam02.mp4");
  const fs::path cut = fs::temp_directory_path() / ("es_cut_" + std::to_string(::getpid()) + ".mp4");
  {
    std::ifstream in(video, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  }
  // The MP4's index (moov) is at its end: half a file cannot be opened.
  EXPECT_NE(error_of(cut).find("cannot open video"), std::string::npos);
  fs::remove(cut);
}

}  // namespace
}  // namespace edgescene::io
