// PCL 1.13 side of bench/compare_supervoxels.sh; built by the script against Debian's libpcl-dev,
// not part of the cloudforge build.
//   pcl_supervoxels FILE RUNS VOXEL SEED COLOUR SPATIAL NORMAL
//     SupervoxelClustering<PointXYZRGBA>::extract on FILE's finite points (x y z rgb), without
//     the single-camera transform (cloudforge has none), timed (octree build included); prints
//     "MEDIAN_SECONDS SUPERVOXELS LABELLED_POINTS FINITE_POINTS"
// PCL's supervoxel clustering is single-threaded.
#include <cstdio>
#include <cstdlib>
#include <map>

#include <pcl/filters/filter.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>
#include <pcl/segmentation/supervoxel_clustering.h>

#include "../median_time.hpp"

using Point = pcl::PointXYZRGBA;
using Cloud = pcl::PointCloud<Point>;

int main(int argc, char** argv) {
  if (argc != 8) {
    std::fprintf(stderr, "usage: pcl_supervoxels FILE RUNS VOXEL SEED COLOUR SPATIAL NORMAL\n");
    return 2;
  }
  Cloud file;
  if (pcl::io::loadPCDFile(argv[1], file) < 0) return 1;
  Cloud::Ptr cloud(new Cloud);
  pcl::Indices kept;
  pcl::removeNaNFromPointCloud(file, *cloud, kept);
  std::map<std::uint32_t, pcl::Supervoxel<Point>::Ptr> clusters;
  std::size_t labelled = 0;
  const double seconds = median_seconds(std::atoi(argv[2]), [&] {
    pcl::SupervoxelClustering<Point> super(static_cast<float>(std::atof(argv[3])),
                                           static_cast<float>(std::atof(argv[4])));
    super.setUseSingleCameraTransform(false);
    super.setInputCloud(cloud);
    super.setColorImportance(static_cast<float>(std::atof(argv[5])));
    super.setSpatialImportance(static_cast<float>(std::atof(argv[6])));
    super.setNormalImportance(static_cast<float>(std::atof(argv[7])));
    clusters.clear();
    super.extract(clusters);
    const pcl::PointCloud<pcl::PointXYZL>::Ptr labels = super.getLabeledCloud();
    labelled = 0;
    for (const auto& p : *labels) labelled += p.label != 0;  // 0: no supervoxel
  });
  std::printf("%.6f %zu %zu %zu\n", seconds, clusters.size(), labelled, cloud->size());
  return 0;
}
