#pragma once
// A video served on loopback by Debian's ffmpeg (MPEG-TS over HTTP, one client), for the live-input
// tests: started on a free port, killed (and reaped) when the object goes, also when a test fails.
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

extern char** environ;

namespace edgescene::test {

inline bool have_ffmpeg() { return std::system("command -v ffmpeg >/dev/null 2>&1") == 0; }

/// A port nothing listens on right now (the kernel's choice for port 0).
inline int free_loopback_port() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  socklen_t len = sizeof a;
  if (bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
      getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
    close(fd);
    return -1;
  }
  close(fd);
  return ntohs(a.sin_port);
}

class LoopbackStreamServer {
 public:
  LoopbackStreamServer(const std::filesystem::path& video, int port)
      : url_("http://127.0.0.1:" + std::to_string(port)) {
    // -re: at the video's own rate, as a camera; looped, so the stream does not end while a test reads it.
    // vtest.avi is MS-MPEG4 v3, which MPEG-TS cannot carry: re-encoded as MPEG-4 part 2 (cheap at 768 × 576).
    std::vector<std::string> args{"ffmpeg", "-nostdin", "-hide_banner", "-loglevel", "error", "-re",   "-stream_loop",
                                  "-1",     "-i",       video.string(), "-an",       "-c:v",  "mpeg4", "-q:v",
                                  "5",      "-f",       "mpegts",       "-listen",   "1",     url_};
    std::vector<char*> argv;
    for (auto& s : args) argv.push_back(s.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
    if (posix_spawnp(&pid_, "ffmpeg", &fa, nullptr, argv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&fa);
  }
  ~LoopbackStreamServer() { stop(); }
  LoopbackStreamServer(const LoopbackStreamServer&) = delete;
  LoopbackStreamServer& operator=(const LoopbackStreamServer&) = delete;

  bool running() const { return pid_ > 0; }
  const std::string& url() const { return url_; }
  /// Kills the server (SIGKILL: the stream drops without a goodbye, as a camera losing power).
  void stop() {
    if (pid_ <= 0) return;
    kill(pid_, SIGKILL);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
  }

 private:
  std::string url_;
  pid_t pid_ = -1;
};

}  // namespace edgescene::test
