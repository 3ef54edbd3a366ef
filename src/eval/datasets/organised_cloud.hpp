#pragma once
// An organised RGB-D point cloud (PCD with width × height, colour, NaN where depth is missing: PCL's
// five_people.pcd, the Kinect grabber clouds) turned back into the colour + depth frame a sensor sees,
// with pinhole intrinsics fitted to the cloud's own points.
#include <Eigen/Core>
#include <cstddef>

#include "core/image.hpp"
#include "eval/datasets/pointcloud_io.hpp"

namespace edgescene::eval {

struct OrganisedRgbd {
  ImageU8 rgb;                                      ///< width × height, RGB; black where the cloud has no colour
  DepthImage depth;                                 ///< z (m) of the pixel's point; 0 where it is not finite or z ≤ 0
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();  ///< fitted: u = fx·x/z + cx, v = fy·y/z + cy
  double fit_rms_px = 0;                            ///< rms of the fit's residuals over the points used (px)
  std::size_t fit_points = 0;                       ///< finite points with z > 0 (all of them enter the fit)
};

/// Pixel (u, v) is point v·width + u, pixel centres at integer coordinates (so an ideal centred camera
/// has cx = (width − 1) / 2). fx, cx and fy, cy are two independent linear least-squares fits of u on
/// x/z and v on y/z. Throws std::invalid_argument when the cloud is not organised (height ≤ 1), has no
/// colour, its sizes disagree, or fewer than 100 finite points (or a degenerate spread) leave the fit
/// undetermined.
OrganisedRgbd rgbd_from_organised_cloud(const PointCloudData& cloud);

}  // namespace edgescene::eval
