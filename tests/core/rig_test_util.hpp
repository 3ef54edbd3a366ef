#pragma once
// Helpers of the rig I/O tests: temporary files and checks on exception messages.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace edgescene::test {

/// A path in a per-process temporary folder (ctest runs tests as separate processes).
inline std::filesystem::path rig_temp_path(const std::string& name) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("edgescene_rig_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir / name;
}

/// Writes `content` to rig_temp_path(name).
inline std::filesystem::path rig_temp_file(const std::string& name, const std::string& content) {
  const std::filesystem::path p = rig_temp_path(name);
  std::ofstream(p, std::ios::binary) << content;
  return p;
}

/// Message of the exception `f` throws ("" when it does not throw).
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

}  // namespace edgescene::test

/// `expr` throws, and its message holds every one of the given substrings.
#define EXPECT_ERROR(expr, ...)                                                                   \
  do {                                                                                            \
    const std::string msg_ = ::edgescene::test::error_of([&] { (void)(expr); });                  \
    EXPECT_FALSE(msg_.empty()) << #expr " did not throw";                                         \
    for (const char* part : {__VA_ARGS__}) EXPECT_NE(msg_.find(part), std::string::npos) << msg_; \
  } while (0)
