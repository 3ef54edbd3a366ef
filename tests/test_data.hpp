#pragma once
// Locating the shared real data sets from tests.
//
// Data lives in ../shared/data next to the repository (override with EDGESCENE_DATA). When a data set
// is absent a test skips with a message, except under CI=true, where absence is a failure.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace edgescene::test {

/// Root of the shared data sets (EDGESCENE_DATA, else <source>/../shared/data).
std::filesystem::path data_root();

/// The source tree and the build tree (one definition here keeps every other test file's compile
/// command the same across checkouts, so ccache shares them).
std::filesystem::path source_dir();
std::filesystem::path binary_dir();
/// A scratch file in the build tree, unique to this test process: <build>/<prefix>_<pid>_<name>.
std::filesystem::path temp_path(const std::string& prefix, const std::string& name);

/// True under CI=true: missing data must fail there, not skip.
bool in_ci();

/// Path of the CLI binary built next to the tests (EDGESCENE_CLI overrides it).
std::filesystem::path cli_binary();

/// Result of one run of the CLI: exit code (-1 if it did not exit normally), stdout, stderr.
struct CliResult {
  int rc = -1;
  std::string out, err;
};
/// Runs `edgescene <args>` (a shell fragment) with stdout and stderr kept apart.
CliResult run_cli(const std::string& args);

}  // namespace edgescene::test

/// Resolves `rel` under the data root into `var`; skips the test (or fails under CI) when absent.
#define ES_REQUIRE_DATA(var, rel)                                                        \
  const std::filesystem::path var = ::edgescene::test::data_root() / (rel);              \
  if (!std::filesystem::exists(var)) {                                                   \
    if (::edgescene::test::in_ci()) FAIL() << "required data missing under CI: " << var; \
    GTEST_SKIP() << "data not found: " << var;                                           \
  }
