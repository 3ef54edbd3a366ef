#include "bench/pcl_baseline.hpp"

#include "bench/timing.hpp"

#ifdef EDGESCENE_HAVE_PCL  // set by src/CMakeLists.txt when PCL is found
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_types.h>
#endif

namespace edgescene::bench {

#ifdef EDGESCENE_HAVE_PCL
bool pcl_available() { return true; }

std::optional<PclFilterRun> run_pcl_filters(const std::vector<Eigen::Vector3f>& pts) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  cloud->reserve(pts.size());
  for (const auto& p : pts) cloud->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  const auto t0 = clock_type::now();
  pcl::PointCloud<pcl::PointXYZ>::Ptr voxels(new pcl::PointCloud<pcl::PointXYZ>);
  pcl::VoxelGrid<pcl::PointXYZ> vg;
  vg.setInputCloud(cloud);
  vg.setLeafSize(0.05f, 0.05f, 0.05f);
  vg.filter(*voxels);
  pcl::PointCloud<pcl::PointXYZ> kept;
  pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor;
  sor.setInputCloud(voxels);
  sor.setMeanK(9);
  sor.setStddevMulThresh(0.5);
  sor.filter(kept);
  PclFilterRun run;
  run.ms = ms_since(t0);
  run.points_out = kept.size();
  return run;
}
#else
bool pcl_available() { return false; }

std::optional<PclFilterRun> run_pcl_filters(const std::vector<Eigen::Vector3f>&) { return std::nullopt; }
#endif

}  // namespace edgescene::bench
