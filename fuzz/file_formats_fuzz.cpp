// libFuzzer target for the file readers a user points the CLI at: the rig formats (`load_rig` with the
// format named, as `rig import --format` and every `--calib` / `--rig` take them), OpenSim TRC, OpenPose
// JSON and the Shelf skeleton text. The first byte picks the reader, the rest is the file. A reader
// returns or throws std::exception with a message; a rig it returns (also with the format detected
// from the content, as `load_rig` does without one) passes validate_rig and holds
// only finite numbers; a TRC or OpenPose result keeps its own counts consistent. Anything else — a
// crash, a sanitizer report, an abort, another exception type — is a finding. Built with
// -fsanitize=fuzzer,address,undefined by scripts/fuzz.
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "core/rig_io.hpp"
#include "eval/datasets/openpose_json.hpp"
#include "eval/datasets/shelf_gt.hpp"
#include "eval/datasets/trc_reader.hpp"

namespace {

using namespace edgescene;

[[noreturn]] void fail(const char* what) {
  std::fprintf(stderr, "file_formats_fuzz: %s\n", what);
  std::abort();
}
void require(bool ok, const char* what) {
  if (!ok) fail(what);
}

// The importers read files: one scratch file per fuzzing process, rewritten for each input and removed
// at exit.
struct ScratchFile {
  std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("edgescene_file_formats_fuzz_" + std::to_string(getpid()));
  ~ScratchFile() {
    std::error_code ignored;
    std::filesystem::remove(path, ignored);
  }
};
const std::filesystem::path& scratch() {
  static const ScratchFile file;
  return file.path;
}

void check_rig(const Rig& rig) {
  validate_rig(rig, "fuzz");  // a rig a loader accepted must pass the loaders' own checks
  for (const Camera& c : rig.cameras) {
    require(c.K().allFinite() && c.R_camera_world().allFinite() && c.t_camera_world().allFinite(),
            "accepted a rig with a non-finite camera");
    require(c.image_size.x() > 0 && c.image_size.y() > 0, "accepted an empty image size");
  }
}

// A refusal is fine when it says why.
void check_refusal(const std::exception& e) {
  require(e.what() && e.what()[0] != '\0', "an error without a message");
  static const bool verbose = std::getenv("EDGESCENE_FUZZ_VERBOSE") != nullptr;  // to see why a seed is refused
  if (verbose) std::fprintf(stderr, "refused: %s\n", e.what());
}

// The format named, and detected from the content (as `load_rig` does without a format).
void load_rig_as(RigFormat format, const std::string& text) {
  {
    std::ofstream out(scratch(), std::ios::binary | std::ios::trunc);
    out << text;
  }
  try {
    check_rig(load_rig(scratch()));
  } catch (const std::exception& e) {
    check_refusal(e);
  }
  check_rig(load_rig(scratch(), format));
}

void parse_trc_text(const std::string& text) {
  const eval::TrcData d = eval::parse_trc(text, "fuzz");
  for (const eval::TrcFrame& f : d.frames)
    require(f.markers.size() == d.marker_names.size(), "a TRC frame with another marker count than the header");
}

void parse_openpose_text(const std::string& text, bool body25b) {
  eval::OpenPoseOptions o;
  o.format = body25b ? eval::OpenPoseFormat::kBody25B : eval::OpenPoseFormat::kBody25;
  for (const Person2D& p : eval::parse_openpose_json(text, "fuzz", o))
    for (const Keypoint2D& k : p.keypoints)
      require(std::isfinite(k.conf) && (k.conf <= 0 || k.px.allFinite()), "a usable keypoint that is not finite");
}

void parse_skeleton(const std::string& text) {
  std::istringstream in(text);
  const eval::SkeletonSequence s = eval::parse_skeleton_text(in, "fuzz");
  for (const auto& f : s.frames)
    for (const auto& b : f.bodies) require(b.joints.cols() == s.joint_count, "a body with another joint count");
}

constexpr std::array<RigFormat, 6> kRigFormats = {RigFormat::kYaml,     RigFormat::k4da,     RigFormat::kVoxelPose,
                                                  RigFormat::kPose2Sim, RigFormat::kPanoptic, RigFormat::kQualisys};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  const int reader = (data[0] + 2) % 10;  // the seeds begin with the digit of their reader
  try {
    if (reader < 6)
      load_rig_as(kRigFormats[reader], text);
    else if (reader == 6)
      parse_trc_text(text);
    else if (reader == 7 || reader == 8)
      parse_openpose_text(text, reader == 8);
    else
      parse_skeleton(text);
  } catch (const std::exception& e) {
    check_refusal(e);
  }
  return 0;
}
