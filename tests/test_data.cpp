#include "test_data.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace edgescene::test {

std::filesystem::path source_dir() { return EDGESCENE_SOURCE_DIR; }
std::filesystem::path binary_dir() { return EDGESCENE_BINARY_DIR; }

std::filesystem::path temp_path(const std::string& prefix, const std::string& name) {
  return binary_dir() / (prefix + "_" + std::to_string(getpid()) + "_" + name);
}

std::filesystem::path data_root() {
  if (const char* env = std::getenv("EDGESCENE_DATA"); env && *env) return env;
  return source_dir().parent_path() / "shared" / "data";
}

bool in_ci() {
  const char* ci = std::getenv("CI");
  return ci && std::string(ci) == "true";
}

std::filesystem::path cli_binary() {
  if (const char* env = std::getenv("EDGESCENE_CLI"); env && *env) return env;  // scripts/test-tsan: build/'s CLI
  return binary_dir() / "src" / "edgescene";
}

CliResult run_cli(const std::string& args) {
  static std::atomic<int> calls{0};  // one stderr file per call: tests run commands side by side on threads
  const std::filesystem::path err =
      std::filesystem::temp_directory_path() /
      ("edgescene_cli_" + std::to_string(getpid()) + "_" + std::to_string(calls++) + ".stderr");
  const std::string cmd = cli_binary().string() + " " + args + " 2>" + err.string();
  CliResult r;
  FILE* p = popen(cmd.c_str(), "r");
  char buf[4096];
  while (p && fgets(buf, sizeof buf, p)) r.out += buf;
  const int status = p ? pclose(p) : -1;
  r.rc = status >= 0 && WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream e(err);
  std::stringstream ss;
  ss << e.rdbuf();
  r.err = ss.str();
  std::filesystem::remove(err);
  return r;
}

}  // namespace edgescene::test
