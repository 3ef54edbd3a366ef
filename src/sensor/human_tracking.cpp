#include "sensor/human_tracking.hpp"

#include <algorithm>
#include <limits>
#include <numeric>

#include "core/semantic_classes.hpp"

namespace edgescene::sensor {

std::vector<int> human_nms(const std::vector<Person2D>& persons, const HumanTrackingOptions& o) {
  std::vector<int> order(persons.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return persons[a].score > persons[b].score; });
  std::vector<int> keep;
  for (int i : order) {
    bool dup = false;
    for (int k : keep) dup = dup || iou(persons[i].box, persons[k].box) > o.nms_iou;
    if (!dup) keep.push_back(i);
  }
  return keep;
}

Detections crops_from_keypoints(const std::vector<Person2D>& persons, const HumanTrackingOptions& o) {
  Detections out;
  for (const Person2D& p : persons) {
    if (p.score <= o.min_person_score) continue;
    Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    int n = 0;
    for (int k = 0; k < kNumCocoJoints; ++k) {
      const Keypoint2D& kp = p.keypoints[k];
      if (!kp.valid() || kp.occluded || !kp.px.allFinite()) continue;
      lo = lo.cwiseMin(kp.px);
      hi = hi.cwiseMax(kp.px);
      ++n;
    }
    if (!n) continue;
    const Eigen::Vector2d c = 0.5 * (lo + hi), h = 0.5 * o.prev_crop_factor * (hi - lo);
    Detection d;
    d.box << c.x() - h.x(), c.y() - h.y(), c.x() + h.x(), c.y() + h.y();
    d.score = std::min(0.99, p.score);
    d.cls = semantic::kPerson;
    d.coco_class = 0;
    d.source = DetectionSource::kKeypoints;
    out.push_back(d);
  }
  return out;
}

Detections nms_detections(Detections dets, double thr) {
  std::stable_sort(dets.begin(), dets.end(), [](const Detection& a, const Detection& b) { return a.score > b.score; });
  Detections keep;
  for (const Detection& d : dets) {
    bool dup = false;
    for (const Detection& k : keep) dup = dup || (k.cls == d.cls && iou(k.box, d.box) > thr);
    if (!dup) keep.push_back(d);
  }
  return keep;
}

}  // namespace edgescene::sensor
