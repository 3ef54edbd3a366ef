// libFuzzer target for the files a user points the CLI at: the rig formats (`load_rig` with the format
// named, as `rig import --format` and every `--calib` / `--rig` take them, and detected from the
// content), OpenSim TRC, OpenPose JSON, the Shelf skeleton text, PLY and PCD point clouds (prior maps),
// PCD's LZF payload, map snapshots, 4DA's detection text (parsed and grouped into persons) and Panoptic
// skeletons. The first byte picks the reader, the rest is the file. A reader
// returns or throws std::exception with a message; what it returns must be consistent: a rig passes
// validate_rig and holds only finite numbers, a TRC frame and a cloud's channels match their counts, a
// snapshot re-encodes to the same map. Anything else — a crash, a sanitizer report, an abort, another
// exception type — is a finding. Built with -fsanitize=fuzzer,address,undefined by scripts/fuzz.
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

#include "backend/map/snapshot.hpp"
#include "core/rig_io.hpp"
#include "eval/datasets/fourda_detections.hpp"
#include "eval/datasets/openpose_json.hpp"
#include "eval/datasets/paf_grouping.hpp"
#include "eval/datasets/panoptic_skeleton.hpp"
#include "eval/datasets/pointcloud_io.hpp"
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
  try {
    validate_rig(rig, "fuzz");  // a rig a loader accepted must pass the loaders' own checks
  } catch (const std::exception& e) {
    std::fprintf(stderr, "file_formats_fuzz: %s\n", e.what());
    fail("accepted a rig that validate_rig refuses");
  }
  for (const Camera& c : rig.cameras) {
    require(c.K().allFinite() && c.R_camera_world().allFinite() && c.t_camera_world().allFinite(),
            "accepted a rig with a non-finite camera");
    require(c.image_size.x() > 0 && c.image_size.y() > 0, "accepted an empty image size");
  }
}

void write_scratch(const std::string& bytes) {
  std::ofstream out(scratch(), std::ios::binary | std::ios::trunc);
  out << bytes;
}

// A refusal is fine when it says why.
void check_refusal(const std::exception& e) {
  require(e.what() && e.what()[0] != '\0', "an error without a message");
  static const bool verbose = std::getenv("EDGESCENE_FUZZ_VERBOSE") != nullptr;  // to see why a seed is refused
  if (verbose) std::fprintf(stderr, "refused: %s\n", e.what());
}

// The format named, and detected from the content (as `load_rig` does without a format).
void load_rig_as(RigFormat format, const std::string& text) {
  write_scratch(text);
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

// A cloud's optional channels have one entry per point, or none.
void read_cloud(bool pcd, const std::string& bytes) {
  write_scratch(bytes);
  const eval::PointCloudData c = pcd ? eval::read_pcd(scratch()) : eval::read_ply(scratch());
  const std::size_t n = c.points.size();
  require(c.colors.empty() || c.colors.size() == n, "a cloud with another colour count than points");
  require(c.labels.empty() || c.labels.size() == n, "a cloud with another label count than points");
  require(c.probs.empty() || c.probs.size() == n, "a cloud with another probability count than points");
  require(c.width >= 0 && c.height >= 1, "a cloud with a negative organisation");
}

// An accepted snapshot re-encodes to a snapshot that decodes to the same bytes again.
void decode_map(const std::string& bytes) {
  const auto* b = reinterpret_cast<const std::uint8_t*>(bytes.data());
  const map::VoxelMap m = map::decode_snapshot({b, bytes.size()});
  const std::vector<std::uint8_t> once = map::encode_snapshot(m);
  require(map::encode_snapshot(map::decode_snapshot(once)) == once, "a snapshot that does not round-trip");
}

// PCD's binary_compressed payload: a 3-byte output size (≤ 16 MiB), then LZF data.
void decompress_lzf(const std::string& bytes) {
  if (bytes.size() < 3) return;
  const auto* b = reinterpret_cast<const std::uint8_t*>(bytes.data());
  const std::size_t out_size = b[0] | (b[1] << 8) | (static_cast<std::size_t>(b[2]) << 16);
  require(eval::lzf_decompress(b + 3, bytes.size() - 3, out_size).size() == out_size, "lzf: wrong output size");
}

// 4DA's bottom-up candidates, then grouped into persons as `eval shelf` does: every grouped keypoint
// that counts is finite.
void parse_and_group_candidates(const std::string& text) {
  std::istringstream in(text);
  const eval::FourDADetections d = eval::parse_fourda_detections(in, "fuzz", {1032, 776});
  for (const eval::Body25Candidates& view : d.frames) {
    for (int p = 0; p < eval::kBody25Pafs; ++p) {
      const auto [a, b] = eval::body25_paf_pairs()[p];
      require(view.paf[p].rows() == static_cast<long>(view.joints[a].size()) &&
                  view.paf[p].cols() == static_cast<long>(view.joints[b].size()),
              "a PAF matrix whose size is not its joints' candidate counts");
    }
    for (const Person2D& person : eval::group_persons(view))
      for (const Keypoint2D& k : person.keypoints)
        require(std::isfinite(k.conf) && (k.conf <= 0 || k.px.allFinite()), "a grouped keypoint that is not finite");
  }
}

void parse_panoptic(const std::string& text) {
  for (const Person3D& p : eval::parse_panoptic_skeleton(text, "fuzz").persons.persons)
    for (const Joint3D& j : p.joints)
      require(!j.valid() || (j.pos.allFinite() && std::isfinite(j.conf)), "a valid Panoptic joint that is not finite");
}

// The readers by the first byte of an input (the seeds begin with their reader's character).
struct Reader {
  char key;
  void (*read)(const std::string& file);
};
constexpr std::array<Reader, 16> kReaders = {{
    {'0', [](const std::string& f) { load_rig_as(RigFormat::kYaml, f); }},
    {'1', [](const std::string& f) { load_rig_as(RigFormat::k4da, f); }},
    {'2', [](const std::string& f) { load_rig_as(RigFormat::kVoxelPose, f); }},
    {'3', [](const std::string& f) { load_rig_as(RigFormat::kPose2Sim, f); }},
    {'4', [](const std::string& f) { load_rig_as(RigFormat::kPanoptic, f); }},
    {'5', [](const std::string& f) { load_rig_as(RigFormat::kQualisys, f); }},
    {'6', parse_trc_text},
    {'7', [](const std::string& f) { parse_openpose_text(f, false); }},
    {'8', [](const std::string& f) { parse_openpose_text(f, true); }},
    {'9', parse_skeleton},
    {'p', [](const std::string& f) { read_cloud(false, f); }},
    {'c', [](const std::string& f) { read_cloud(true, f); }},
    {'m', decode_map},
    {'z', decompress_lzf},
    {'d', parse_and_group_candidates},
    {'k', parse_panoptic},
}};

// The reader whose key the byte is; any other byte picks one by its value.
const Reader& reader_for(uint8_t first) {
  for (const Reader& r : kReaders)
    if (static_cast<uint8_t>(r.key) == first) return r;
  return kReaders[first % kReaders.size()];
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  try {
    reader_for(data[0]).read(std::string(reinterpret_cast<const char*>(data) + 1, size - 1));
  } catch (const std::exception& e) {
    check_refusal(e);
  }
  return 0;
}
