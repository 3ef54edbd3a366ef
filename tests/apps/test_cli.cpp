#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "test_data.hpp"

namespace {

std::string run(const std::string& args, int* rc) {
  const auto r = edgescene::test::run_cli(args);
  *rc = r.rc;
  return r.out + r.err;
}

TEST(Cli, HelpListsSubcommandsAndUnknownFails) {
  int rc = 0;
  const std::string help = run("--help", &rc);
  EXPECT_EQ(rc, 0);
  EXPECT_NE(help.find("edgescene"), std::string::npos);
  run("no-such-command", &rc);
  EXPECT_NE(rc, 0);
}

// --realtime: an impossible priority is a clear error before anything starts; a valid one either runs
// (root / CAP_SYS_NICE, as here and in CI) or is refused with the reason, never ignored silently.
TEST(Cli, RealtimeSchedulingIsAppliedOrRefusedWithAReason) {
  int rc = 0;
  std::string out = run("bench latency --sensors 4 --realtime 200 --duration 1", &rc);
  EXPECT_NE(rc, 0);
  EXPECT_NE(out.find("--realtime: real-time priority 200 is outside 1..99"), std::string::npos) << out;
  out =
      run("backend --rig sim:4 --listen tcp://127.0.0.1:5921 --viewer-port -1 --duration 0.5 --realtime 1 "
          "--deferred-occlusion --json",
          &rc);
  if (rc == 0) {
    EXPECT_NE(out.find("\"fused_frames\""), std::string::npos) << out;
  } else {
    EXPECT_NE(out.find("SCHED_FIFO refused"), std::string::npos) << out;
  }
}

}  // namespace
