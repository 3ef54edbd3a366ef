#pragma once
// The npm reference readers of MCAP (scripts/fetch_test_js) as an independent checker: tests/io/read_mcap.mjs
// reads a file with @mcap/core and decodes every message with the file's own schemas.
#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <string>

#include "test_data.hpp"

namespace edgescene::test {

/// The reference readers' summary of `file` (mode: "indexed" or "stream"), or {"failed": output}.
inline nlohmann::json read_mcap(const std::string& mode, const std::filesystem::path& file,
                                const std::string& flags = "") {
  const std::string cmd = "node " + (source_dir() / "tests/io/read_mcap.mjs").string() + " " + mode + " " +
                          file.string() + " " + flags + " 2>&1";
  std::FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 65536> buf{};
  while (std::size_t n = std::fread(buf.data(), 1, buf.size(), p)) out.append(buf.data(), n);
  const int rc = pclose(p);
  nlohmann::json j = nlohmann::json::parse(out, nullptr, false);
  if (rc != 0 || !j.is_object()) return nlohmann::json{{"failed", out}};
  return j;
}

/// Expects a decoded /skeletons message's joints (read_mcap.mjs: track id → [[x,y,z]…] of the valid
/// joints) to equal a poses3d line's persons exactly; adds the joints compared to *joints.
inline void expect_skeleton_joints_equal(const nlohmann::json& joints_by_id, const nlohmann::json& persons,
                                         long* joints) {
  ASSERT_EQ(joints_by_id.size(), persons.size());
  for (const nlohmann::json& p : persons) {
    const nlohmann::json& got = joints_by_id[std::to_string(p["id"].get<int>())];
    std::size_t k = 0;
    for (const nlohmann::json& want : p["joints"]) {
      if (want.is_null()) continue;
      ASSERT_LT(k, got.size());
      for (int c = 0; c < 3; ++c) EXPECT_DOUBLE_EQ(got[k][c].get<double>(), want[c].get<double>());
      ++k, ++*joints;
    }
    EXPECT_EQ(k, got.size());
  }
}

}  // namespace edgescene::test

// The reference readers, or a skip (a failure under CI=true) when scripts/fetch_test_js has not run.
#define ES_REQUIRE_JS()                                                                        \
  if (!std::filesystem::exists(::edgescene::test::source_dir() /                               \
                               "third_party/npm-test/node_modules/@mcap/core/package.json")) { \
    if (::edgescene::test::in_ci()) FAIL() << "run scripts/fetch_test_js";                     \
    GTEST_SKIP() << "the npm reference readers are missing (scripts/fetch_test_js)";           \
  }
