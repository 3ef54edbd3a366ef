#pragma once
// Side-by-side comparison of our fused 3D persons with a peer system's 3D result on the same 2D
// detections (e.g. Pose2Sim's on its demo): for each peer person, the track that matches it, the 3D
// distance between the two, both systems' reprojection error computed the same way, and both
// systems' bone lengths.
//
// Reprojection, the same for both: in each view the 2D detection matched to the peer person (the
// nearest by mean pixel distance to the peer's projection, greedily over the peer persons, within
// view_gate_px) is compared with both systems' projected joints, over the joints both estimated and
// whose 2D confidence exceeds min_conf.
#include <string>
#include <vector>

#include "core/person.hpp"
#include "core/rig.hpp"

namespace edgescene::eval {

struct PeerComparisonOptions {
  double min_conf = 0.3;      ///< 2D joints compared (Pose2Sim's likelihood threshold)
  double view_gate_px = 100;  ///< a 2D detection farther from the peer's projection is no match (our choice)
  double match_gate_m = 0.5;  ///< a track farther from the peer person (mean over joints) is no match
};

/// A peer person's 3D joints per frame (same frame indexing as ours; invalid joints where it has none).
struct PeerPerson {
  std::string name;
  std::vector<Person3D> frames;
};

struct BoneComparison {
  std::string name;
  double ours_m = 0, peer_m = 0;  ///< mean length over the compared frames (NaN when never seen)
};

struct PeerPersonComparison {
  std::string name;
  int track_id = -1;                                 ///< our matched track (-1: none)
  int frames_compared = 0;                           ///< frames where both have the person
  double distance_median_m = 0, distance_p90_m = 0;  ///< per joint, over the common joints
  double reprojection_median_ours_px = 0, reprojection_median_peer_px = 0;
  long reprojection_samples = 0;
  std::vector<BoneComparison> bones;
};

/// The limb bones and widths both systems estimate: (name, joint a, joint b).
struct NamedBone {
  const char* name;
  int a, b;
};
const std::vector<NamedBone>& compared_bones();

/// frames: frames × views (camera ids in the rig); ours: our published persons per frame.
std::vector<PeerPersonComparison> compare_with_peer(const Rig& rig, const std::vector<std::vector<PoseView>>& frames,
                                                    const std::vector<std::vector<Person3D>>& ours,
                                                    const std::vector<PeerPerson>& peer,
                                                    const PeerComparisonOptions& options = {});

/// Median and p-quantile helpers (NaN for no samples).
double quantile(std::vector<double> v, double q);

}  // namespace edgescene::eval
