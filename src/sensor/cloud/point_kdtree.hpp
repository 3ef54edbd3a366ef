#pragma once
// A nanoflann KD-tree over a contiguous array of float points (internal to the cloud chain; include
// only from .cpp files: nanoflann is a large header).
#include <Eigen/Core>
#include <nanoflann.hpp>
#include <span>

namespace edgescene::sensor::cloud {

struct PointSpanAdaptor {
  std::span<const Eigen::Vector3f> pts;
  std::size_t kdtree_get_point_count() const { return pts.size(); }
  float kdtree_get_pt(std::size_t i, std::size_t d) const { return pts[i][static_cast<int>(d)]; }
  template <class Bbox>
  bool kdtree_get_bbox(Bbox&) const {
    return false;
  }
};

using PointKdTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, PointSpanAdaptor>,
                                                        PointSpanAdaptor, 3, std::uint32_t>;

}  // namespace edgescene::sensor::cloud
