// The viewer: JSON messages, the HTTP side of the server, and a screenshot of the page in headless
// Chromium against a running `edgescene demo` (skeleton and voxel colours must be on screen).
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <png.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <thread>

#include "core/semantic_classes.hpp"
#include "test_data.hpp"
#include "viewer/scene_json.hpp"
#include "viewer/viewer_server.hpp"

namespace edgescene::viewer {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string http_get(int port, const std::string& path) {
  const int s = socket(AF_INET, SOCK_STREAM, 0);
  timeval tv{5, 0};
  setsockopt(s, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (connect(s, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    close(s);
    return "";
  }
  const std::string req = "GET " + path + " HTTP/1.1\r\nHost: localhost\r\nConnection: close\r\n\r\n";
  send(s, req.data(), req.size(), 0);
  std::string out;
  char buf[65536];
  for (ssize_t n; (n = recv(s, buf, sizeof buf, 0)) > 0;) out.append(buf, static_cast<std::size_t>(n));
  close(s);
  return out;
}

TEST(SceneJson, FrustumsSitAtTheCameraAndPersonsCarryOcclusionByMajority) {
  Rig rig;
  Eigen::Matrix3d K;
  K << 500, 0, 320, 0, 500, 240, 0, 0, 1;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(1, 2, 3);
  rig.cameras.emplace_back("cam_a", CameraKind::kRgbd, Eigen::Vector2i(640, 480), K, Distortion{}, T);
  const json scene = json::parse(scene_json(rig, {0.5}));
  EXPECT_EQ(scene["type"], "scene");
  ASSERT_EQ(scene["cameras"].size(), 1u);
  for (const auto& c : scene["cameras"][0]["corners"]) EXPECT_NEAR(c[2].get<double>(), 3.5, 1e-9);  // z = depth ahead
  EXPECT_EQ(scene["palette"].size(), static_cast<std::size_t>(semantic::kNumClasses));
  EXPECT_FALSE(scene["bones"].empty());

  Persons3D ps;
  Person3D p;
  p.id = 7;
  p.joints[0].pos = {1, 1, 1.7};
  p.joints[0].conf = 1;
  p.joints[5].pos = {1, 1, 1.4};
  p.joints[5].conf = 1;
  ps.persons.push_back(p);
  std::vector<Feedback> fb(3);
  for (int i = 0; i < 3; ++i) {
    FeedbackPerson q;
    q.track_id = 7;
    q.joints[0].score = q.joints[5].score = 1;
    q.joints[0].occluded = i < 2;   // 2 of 3 views: occluded
    q.joints[5].occluded = i == 0;  // 1 of 3: not
    fb[i].persons.push_back(q);
  }
  const json j = json::parse(persons_json(ps, fb));
  ASSERT_EQ(j["persons"].size(), 1u);
  EXPECT_EQ(j["persons"][0]["id"], 7);
  EXPECT_EQ(j["persons"][0]["joints"][0][3], 1);
  EXPECT_EQ(j["persons"][0]["joints"][5][3], 0);
  EXPECT_TRUE(j["persons"][0]["joints"][1].is_null());
}

TEST(ViewerServer, ServesThePageRefusesEscapesAndReportsItsPort) {
  ViewerOptions o;
  o.port = 0;
  o.bind = "127.0.0.1";
  ViewerServer server(o);
  server.start();
  ASSERT_GT(server.port(), 0);
  const std::string page = http_get(server.port(), "/");
  EXPECT_NE(page.find("200 OK"), std::string::npos);
  EXPECT_NE(page.find("edgescene viewer"), std::string::npos);
  EXPECT_NE(http_get(server.port(), "/../CMakeLists.txt").find("404"), std::string::npos);
  EXPECT_NE(http_get(server.port(), "/nothing.js").find("404"), std::string::npos);
  if (server.has_three()) {
    EXPECT_NE(http_get(server.port(), "/three/three.module.js").find("text/javascript"), std::string::npos);
  }
  server.broadcast("{\"type\":\"status\"}");  // no clients: nothing to do, must not crash
  server.stop();
}

struct Png {
  int w = 0, h = 0;
  std::vector<std::uint8_t> rgba;
};
Png read_png(const fs::path& file) {
  Png p;
  png_image img{};
  img.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&img, file.c_str())) return p;
  img.format = PNG_FORMAT_RGBA;
  p.rgba.resize(PNG_IMAGE_SIZE(img));
  if (!png_image_finish_read(&img, nullptr, p.rgba.data(), 0, nullptr)) return {};
  p.w = static_cast<int>(img.width);
  p.h = static_cast<int>(img.height);
  return p;
}

bool have(const char* tool) {
  return std::system((std::string("command -v ") + tool + " >/dev/null 2>&1").c_str()) == 0;
}

TEST(ViewerScreenshot, DemoPageShowsSkeletonsAndVoxelColours) {
  const fs::path src = ::edgescene::test::source_dir();
  const bool ready =
      have("chromium") && have("node") && fs::exists(src / "third_party/three/package/build/three.module.js");
  if (!ready) {
    if (test::in_ci()) FAIL() << "chromium, node or three.js missing under CI (scripts/setup installs them)";
    GTEST_SKIP() << "chromium, node or third_party/three missing (run scripts/setup)";
  }
  const int port = 18500 + getpid() % 400, viewer = port + 450;
  const pid_t demo = fork();
  if (demo == 0) {
    const std::string bin = test::cli_binary().string();
    freopen("/dev/null", "w", stdout);
    freopen("/dev/null", "w", stderr);
    execl(bin.c_str(), bin.c_str(), "demo", "--duration", "60", "--port", std::to_string(port).c_str(), "--viewer-port",
          std::to_string(viewer).c_str(), "--json", static_cast<char*>(nullptr));
    _exit(127);
  }
  const fs::path shot = ::edgescene::test::binary_dir() / "viewer_screenshot.png";
  fs::remove(shot);
  std::this_thread::sleep_for(std::chrono::seconds(3));  // world + backend + first map
  const std::string cmd = "timeout 90 node --no-warnings " + (src / "tests/viewer/screenshot.mjs").string() +
                          " http://127.0.0.1:" + std::to_string(viewer) + "/ " + shot.string() + " 45";
  FILE* pipe = popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  while (pipe && fgets(buf, sizeof buf, pipe)) out += buf;
  if (pipe) pclose(pipe);
  kill(demo, SIGTERM);
  int status = 0;
  waitpid(demo, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "the demo must stop cleanly on SIGTERM";
  const json r = json::parse(out.substr(0, out.find('\n')), nullptr, false);
  ASSERT_TRUE(r.is_object()) << out;
  EXPECT_TRUE(r.value("ok", false)) << out;
  const Png png = read_png(shot);
  ASSERT_GT(png.w, 0) << "no screenshot at " << shot;

  auto near = [](const std::uint8_t* px, int r, int g, int b, int tol) {
    return std::abs(px[0] - r) <= tol && std::abs(px[1] - g) <= tol && std::abs(px[2] - b) <= tol;
  };
  long skeleton = 0, voxel = 0, distinct_bg = 0;
  const std::uint8_t* bg = png.rgba.data();
  for (long i = 0; i < static_cast<long>(png.w) * png.h; ++i) {
    const std::uint8_t* px = png.rgba.data() + 4 * i;
    if (!near(px, bg[0], bg[1], bg[2], 12)) ++distinct_bg;
    if (near(px, 0x00, 0xff, 0xa0, 40) || near(px, 0xff, 0x8c, 0x00, 30)) ++skeleton;  // bones / occluded joints
    for (int c = 1; c < semantic::kNumClasses; ++c) {
      const auto col = semantic::class_color(c);
      if (c == semantic::kPerson || (col.r == col.g && col.g == col.b)) continue;  // grey classes look like UI
      if (near(px, col.r, col.g, col.b, 20)) {
        ++voxel;
        break;
      }
    }
  }
  const long total = static_cast<long>(png.w) * png.h;
  EXPECT_GT(distinct_bg, total / 50) << "screenshot is (nearly) blank";
  EXPECT_GT(skeleton, 100) << "no skeleton colours";
  EXPECT_GT(voxel, 2000) << "no voxel class colours";
}

}  // namespace
}  // namespace edgescene::viewer
