#include "runtime/run_results.hpp"

#include "runtime/demo_world.hpp"
#include "core/rig_io.hpp"

namespace edgescene::runtime {

Rig load_rig_arg(const std::string& arg) {
  if (arg == "sim" || arg.rfind("sim:", 0) == 0) return make_demo_rig(demo_world_options(arg));
  return load_rig(arg);
}

nlohmann::json result_line(const pose3d::PoseFrameResult& r) {
  using nlohmann::json;
  json persons = json::array();
  for (const Person3D& p : r.fused.persons) {
    json joints = json::array();
    for (const Joint3D& j : p.joints)
      joints.push_back(j.valid() ? json::array({j.pos.x(), j.pos.y(), j.pos.z()}) : json(nullptr));
    persons.push_back({{"id", p.id}, {"views", p.views}, {"joints", joints}});
  }
  json feedback = json::array();
  for (const Feedback& f : r.feedback) {
    int occluded = 0;
    for (const auto& fp : f.persons) occluded += fp.num_occluded();
    feedback.push_back({{"camera", f.camera_id}, {"persons", f.persons.size()}, {"occluded", occluded}});
  }
  return {{"stamp", r.stamp}, {"persons", persons}, {"feedback", feedback}};
}

}  // namespace edgescene::runtime
