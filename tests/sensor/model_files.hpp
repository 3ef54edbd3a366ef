#pragma once
// Locating the converted networks and the converter's golden tensors in third_party/ (scripts/fetch_models).
// Absent: the test skips with a message, except under CI=true (CI runs scripts/setup first).
#include <filesystem>
#include <string>

#include "test_data.hpp"

namespace edgescene::test {

inline std::filesystem::path third_party_dir() { return ::edgescene::test::source_dir() / "third_party"; }
inline std::filesystem::path model_path(const std::string& name) {
  return third_party_dir() / "models" / (name + ".onnx");
}

}  // namespace edgescene::test

/// Skips (or fails under CI) unless `path` exists: model files, golden tensors, opencv-doc samples.
#define ES_REQUIRE_FILE(var, path_expr)                                                  \
  const std::filesystem::path var = (path_expr);                                         \
  if (!std::filesystem::exists(var)) {                                                   \
    if (::edgescene::test::in_ci()) FAIL() << "required file missing under CI: " << var; \
    GTEST_SKIP() << "not found (run scripts/setup): " << var;                            \
  }
