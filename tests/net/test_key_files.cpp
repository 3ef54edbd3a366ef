// CURVE key files: `edgescene keygen` writes the secret 0600 (also over an existing 0644 file), and a
// secret key file that group or others can read is refused, naming the file and the fix.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "net/transport.hpp"
#include "test_data.hpp"

namespace edgescene::net {
namespace {

namespace fs = std::filesystem;

unsigned mode_of(const fs::path& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0 ? static_cast<unsigned>(st.st_mode & 07777) : 0u;
}

struct TempDir {
  fs::path dir = fs::temp_directory_path() / ("es_keys_" + std::to_string(getpid()));
  TempDir() {
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~TempDir() { fs::remove_all(dir); }
};

TEST(KeyFiles, KeygenWritesTheSecretOwnerOnly) {
  const TempDir t;
  const fs::path key = t.dir / "server.key";
  const ::mode_t old = ::umask(022);  // the usual umask: 0644 for ordinary files
  const test::CliResult r = test::run_cli("keygen " + key.string() + " --json");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(mode_of(key), 0600u);
  const CurveKeys k = load_curve_keys(key.string());
  EXPECT_EQ(k.public_key.size(), 40u);
  EXPECT_EQ(k.secret_key.size(), 40u);

  // Over an existing world-readable file: the new file is 0600 too (an O_TRUNC would keep 0644).
  const fs::path existing = t.dir / "old.key";
  std::ofstream(existing) << "x\n";
  ::chmod(existing.c_str(), 0644);
  ASSERT_EQ(test::run_cli("keygen " + existing.string()).rc, 0);
  EXPECT_EQ(mode_of(existing), 0600u);
  EXPECT_EQ(load_curve_keys(existing.string()).secret_key.size(), 40u);
  for (const auto& e : fs::directory_iterator(t.dir))
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << "temporary left behind: " << e.path();
  ::umask(old);
}

TEST(KeyFiles, ReadableSecretKeyIsRefusedWithTheFix) {
  const TempDir t;
  const fs::path key = t.dir / "open.key";
  save_curve_keys(make_curve_keys(), key.string());
  for (const unsigned mode : {0644u, 0640u, 0604u, 0660u}) {
    ::chmod(key.c_str(), mode);
    try {
      load_curve_keys(key.string());
      ADD_FAILURE() << "mode " << std::oct << mode << " accepted";
    } catch (const std::runtime_error& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find(key.string()), std::string::npos) << m;
      EXPECT_NE(m.find("chmod 600 " + key.string()), std::string::npos) << m;
    }
  }
  ::chmod(key.c_str(), 0400);
  EXPECT_NO_THROW(load_curve_keys(key.string()));

  // A public-only file (what sensors and --authorised need) may be world-readable.
  const fs::path pub = t.dir / "server.pub";
  std::ofstream(pub) << load_curve_keys(key.string()).public_key << '\n';
  ::chmod(pub.c_str(), 0644);
  EXPECT_TRUE(load_curve_keys(pub.string()).secret_key.empty());

  // The CLI says so in one line and exits non-zero.
  ::chmod(key.c_str(), 0644);
  const test::CliResult r =
      test::run_cli("backend --rig sim:2 --listen tcp://127.0.0.1:" + std::to_string(25000 + getpid() % 300 * 2) +
                    " --viewer-port -1 --duration 1 --curve-key " + key.string() + " --authorised " + pub.string());
  EXPECT_NE(r.rc, 0);
  EXPECT_NE(r.err.find("chmod 600 " + key.string()), std::string::npos) << r.err;
}

}  // namespace
}  // namespace edgescene::net
