// Bad arguments and bad files are one clear line naming what is wrong, never a spin, a random port,
// a bare "stoi" or std::bad_alloc: rig specs, ports, point cloud priors with absurd headers.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "test_data.hpp"

namespace {

namespace fs = std::filesystem;

fs::path tmp(const std::string& name) { return ::edgescene::test::temp_path("test_cli_errors", name); }

// Runs the CLI, expects failure, returns stderr's error line (the whole of stderr when there is none).
std::string error_of(const std::string& args) {
  const auto r = edgescene::test::run_cli(args);
  EXPECT_NE(r.rc, 0) << args;
  const auto at = r.err.find("error: ");
  return at == std::string::npos ? r.err : r.err.substr(at, r.err.find('\n', at) - at);
}

TEST(CliErrors, RigSpecsAreCheckedBeforeAnythingStarts) {
  std::string e = error_of("backend --rig sim:100000 --viewer-port -1 --duration 1");
  EXPECT_NE(e.find("rig 'sim:100000': N must be 1..1000"), std::string::npos) << e;
  e = error_of("backend --rig sim:abc --viewer-port -1 --duration 1");
  EXPECT_NE(e.find("rig 'sim:abc': N must be an integer"), std::string::npos) << e;
  e = error_of("backend --rig sim:0 --viewer-port -1 --duration 1");
  EXPECT_NE(e.find("rig 'sim:0': N must be 1..1000"), std::string::npos) << e;
  e = error_of("replay nothing.esrec --rig sim:4x");
  EXPECT_NE(e.find("rig 'sim:4x': N must be an integer"), std::string::npos) << e;
  e = error_of("backend --rig " + tmp("missing_rig.yaml").string() + " --viewer-port -1 --duration 1");
  EXPECT_NE(e.find(tmp("missing_rig.yaml").string()), std::string::npos) << e;
}

TEST(CliErrors, PortsOutsideTheirRangeAreRefused) {
  std::string e = error_of("backend --rig sim:4 --listen tcp://127.0.0.1:99999 --viewer-port -1 --duration 1");
  EXPECT_NE(e.find("--listen: endpoint 'tcp://127.0.0.1:99999': port must be 1..65535"), std::string::npos) << e;
  e = error_of("backend --rig sim:4 --listen tcp://127.0.0.1:65535 --viewer-port -1 --duration 1");
  EXPECT_NE(e.find("outputs go on port + 1"), std::string::npos) << e;
  e = error_of("backend --rig sim:4 --listen tcp://127.0.0.1:5x --viewer-port -1 --duration 1");
  EXPECT_NE(e.find("port must be 1..65535"), std::string::npos) << e;
  e = error_of("backend --rig sim:4 --listen tcp://127.0.0.1:25990 --viewer-port 99999 --duration 1");
  EXPECT_NE(e.find("--viewer-port 99999: must be 1..65535, 0 (any free port) or -1 (no viewer)"), std::string::npos)
      << e;
  e = error_of("replay nothing.esrec --to tcp://127.0.0.1:70000");
  EXPECT_NE(e.find("port must be 1..65535"), std::string::npos) << e;
  e = error_of("record --listen tcp://127.0.0.1:0 --out " + tmp("x.esrec").string());
  EXPECT_NE(e.find("port must be 1..65535"), std::string::npos) << e;
  const auto r = edgescene::test::run_cli("demo --port 99999 --duration 1");
  EXPECT_NE(r.rc, 0);
  EXPECT_NE(r.err.find("99999"), std::string::npos) << r.err;
}

TEST(CliErrors, AbsurdPointCloudHeadersNameTheFileBeforeAllocating) {
  struct Case {
    std::string name, text, expect;
  };
  const std::vector<Case> cases{
      {"huge.ply",
       "ply\nformat binary_little_endian 1.0\nelement vertex 900000000000\nproperty float x\nproperty float y\n"
       "property float z\nend_header\n0123456789ab",
       "the header promises 900000000000 points"},
      {"truncated.ply",
       "ply\nformat ascii 1.0\nelement vertex 1000\nproperty float x\nproperty float y\nproperty float z\n"
       "end_header\n1 2 3\n4 5 6\n",
       "the header promises 1000 points"},
      {"count.ply", "ply\nformat ascii 1.0\nelement vertex lots\nproperty float x\nend_header\n",
       "count 'lots' is not an integer"},
      {"absurd.pcd",
       "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1000000000\nHEIGHT 1000000\n"
       "DATA binary\n0123",
       "points of at least 12 bytes"},
      {"width.pcd", "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH abc\nHEIGHT 1\nDATA ascii\n",
       "WIDTH 'abc' is not an integer"},
      {"size.pcd", "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 99\nTYPE F F F\nWIDTH 1\nHEIGHT 1\nDATA ascii\n1 2 3\n",
       "SIZE of z 99 is outside 1..8"},
      {"value.pcd", "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nHEIGHT 1\nDATA ascii\n1 two 3\n",
       "malformed value"},
  };
  for (const Case& c : cases) {
    const fs::path f = tmp(c.name);
    std::ofstream(f, std::ios::binary) << c.text;
    const std::string e = error_of("map build --rgbd " + tmp("no_such_dir").string() + " --prior " + f.string() +
                                   " --out " + tmp("out.ply").string());
    EXPECT_NE(e.find(f.string() + ": "), std::string::npos) << c.name << ": " << e;
    EXPECT_NE(e.find(c.expect), std::string::npos) << c.name << ": " << e;
    EXPECT_EQ(e.find("bad_alloc"), std::string::npos) << e;
    fs::remove(f);
  }
  const std::string e =
      error_of("backend --rig sim:4 --viewer-port -1 --duration 1 --prior-map " + tmp("none.esmap").string());
  EXPECT_NE(e.find(tmp("none.esmap").string()), std::string::npos) << e;
}

}  // namespace
