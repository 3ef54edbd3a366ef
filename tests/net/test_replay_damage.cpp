// A recorded run with damaged messages replays to the intact run's map minus those messages; a backend
// drops (and counts) frames stamped before it started, as a sensor's outage backlog is.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "recording_test_util.hpp"
#include "test_data.hpp"

namespace edgescene::net {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

fs::path tmp(const std::string& name) { return ::edgescene::test::temp_path("test_replay_damage", name); }

std::vector<std::uint8_t> slurp(const fs::path& f) {
  std::ifstream in(f, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
void dump(const fs::path& f, const std::vector<std::uint8_t>& b) {
  std::ofstream(f, std::ios::binary)
      .write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

// A short live run of 4 simulated sensors (RGB-D ones send clouds), recorded by `record`.
fs::path record_run(const std::string& endpoint) {
  const fs::path rec = tmp("run.esrec");
  test::CliResult r, s;
  std::thread recorder(
      [&] { r = test::run_cli("record --listen " + endpoint + " --out " + rec.string() + " --duration 10 --json"); });
  std::thread sensors([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // the recorder has bound
    s = test::run_cli("sensor --input sim --rig sim:4 --backend " + endpoint + " --duration 6 --json");
  });
  sensors.join();
  recorder.join();
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(s.rc, 0) << s.err;
  return rec;
}

json replay(const fs::path& rec, const fs::path& snapshot) {
  const auto r = test::run_cli("replay " + rec.string() + " --rig sim:4 --snapshot " + snapshot.string() + " --json");
  EXPECT_EQ(r.rc, 0) << r.err;
  return json::parse(r.out, nullptr, false);
}

TEST(ReplayDamage, ReproducesTheIntactMapMinusTheDamagedMessages) {
  const std::string ep = "tcp://127.0.0.1:" + std::to_string(24700 + getpid() % 150 * 2);
  const fs::path rec = record_run(ep), damaged = tmp("damaged.esrec"), removed = tmp("removed.esrec");
  const fs::path s_intact = tmp("intact.esmap"), s_damaged = tmp("damaged.esmap"), s_removed = tmp("removed.esmap");
  const json intact = replay(rec, s_intact);
  ASSERT_TRUE(intact.is_object());
  ASSERT_GT(intact["map_voxels"].get<long>(), 1000) << intact.dump();
  EXPECT_EQ(intact["damaged_records"].get<long>(), 0);

  // Damage two clouds and two pose lists in the middle of the run (20 flipped bytes each, past the
  // record header, so that every damage costs exactly one record), and build the same recording with
  // those records left out.
  const std::vector<std::uint8_t> bytes = slurp(rec);
  const auto spans = recording_test::record_spans(bytes);
  ASSERT_GT(spans.size(), 100u);
  std::vector<std::size_t> hit;
  for (const char* topic : {"cloud/", "poses/"}) {
    std::vector<std::size_t> of_topic;
    for (std::size_t i = spans.size() / 4; i < spans.size(); ++i)
      if (spans[i].topic.rfind(topic, 0) == 0) of_topic.push_back(i);
    ASSERT_GE(of_topic.size(), 2u) << topic;
    hit.push_back(of_topic.front());
    hit.push_back(of_topic[of_topic.size() / 2]);
  }
  std::vector<std::uint8_t> bad = bytes, cut(bytes.begin(), bytes.begin() + 8);
  for (std::size_t i : hit)
    for (int k = 0; k < 20; ++k) bad[spans[i].offset + 40 + k * (spans[i].size - 40) / 20] ^= 0xA5;
  for (std::size_t i = 0; i < spans.size(); ++i)
    if (std::find(hit.begin(), hit.end(), i) == hit.end())
      cut.insert(cut.end(), bytes.begin() + spans[i].offset, bytes.begin() + spans[i].offset + spans[i].size);
  dump(damaged, bad);
  dump(removed, cut);

  const json jd = replay(damaged, s_damaged), jr = replay(removed, s_removed);
  ASSERT_TRUE(jd.is_object() && jr.is_object());
  EXPECT_EQ(jd["damaged_records"].get<long>(), 4) << jd.dump();
  EXPECT_EQ(jr["damaged_records"].get<long>(), 0);
  EXPECT_EQ(jd["records"].get<long>(), static_cast<long>(spans.size()) - 4);
  EXPECT_EQ(jd["bad"].get<long>(), 0) << "a damaged message reached the decoder";
  EXPECT_FALSE(jd["torn_tail"].get<bool>());
  EXPECT_EQ(jd["map_voxels"], jr["map_voxels"]);
  EXPECT_EQ(jd["fused_frames"], jr["fused_frames"]);
  EXPECT_GT(jd["map_voxels"].get<long>(), intact["map_voxels"].get<long>() / 2)
      << "the damage cost more than its messages";
  EXPECT_EQ(slurp(s_damaged), slurp(s_removed)) << "the maps differ";

  // The same recording republished to a backend started after it: every frame predates the backend.
  const std::string ep2 = "tcp://127.0.0.1:" + std::to_string(25100 + getpid() % 150 * 2);
  test::CliResult be, rp;
  std::thread backend(
      [&] { be = test::run_cli("backend --rig sim:4 --listen " + ep2 + " --viewer-port -1 --duration 4 --json"); });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  rp = test::run_cli("replay " + rec.string() + " --to " + ep2 + " --connect-wait 1.5 --json");
  backend.join();
  ASSERT_EQ(be.rc, 0) << be.err;
  ASSERT_EQ(rp.rc, 0) << rp.err;
  const json b = json::parse(be.out, nullptr, false);
  ASSERT_TRUE(b.is_object()) << be.out;
  EXPECT_EQ(b["received"].get<long>(), static_cast<long>(spans.size())) << b.dump();
  EXPECT_EQ(b["stale_at_start"].get<long>(), static_cast<long>(spans.size())) << b.dump();
  EXPECT_EQ(b["fused_frames"].get<long>(), 0);
  EXPECT_EQ(b["map_voxels"].get<long>(), 0);
  EXPECT_NE(be.err.find("stamped before it started"), std::string::npos) << be.err;
  for (const auto& f : {rec, damaged, removed, s_intact, s_damaged, s_removed}) fs::remove(f);
}

}  // namespace
}  // namespace edgescene::net
