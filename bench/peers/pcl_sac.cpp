// PCL 1.13 side of bench/compare_segmentation.sh, same arguments and output as
// bench/sac_timer.cpp (THREADS is ignored: PCL's SACSegmentation is single-threaded):
// pcl::SACSegmentation<pcl::PointXYZ> with SACMODEL_PLANE, SAC_RANSAC, setOptimizeCoefficients
// (the least-squares refit and recount, as ours), setDistanceThreshold(THRESHOLD),
// setMaxIterations(MAX_ITERATIONS), probability 0.99 (PCL's default). NaN points are removed
// before timing (PCL would otherwise score them every iteration). Built by the script against
// Debian's libpcl-dev; not part of the cloudforge build.
#include <cstdio>
#include <cstdlib>
#include <vector>

#include <pcl/ModelCoefficients.h>
#include <pcl/filters/filter.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>
#include <pcl/segmentation/sac_segmentation.h>

#include "../median_time.hpp"

int main(int argc, char** argv) {
  if (argc < 5) return 2;
  using Cloud = pcl::PointCloud<pcl::PointXYZ>;
  Cloud::Ptr raw(new Cloud), cloud(new Cloud);
  if (pcl::io::loadPCDFile(argv[1], *raw) < 0) return 1;
  std::vector<int> kept;
  pcl::removeNaNFromPointCloud(*raw, *cloud, kept);
  pcl::ModelCoefficients coefficients;
  pcl::PointIndices inliers;
  const double seconds = median_seconds(std::atoi(argv[2]), [&] {
    pcl::SACSegmentation<pcl::PointXYZ> seg;
    seg.setOptimizeCoefficients(true);
    seg.setModelType(pcl::SACMODEL_PLANE);
    seg.setMethodType(pcl::SAC_RANSAC);
    seg.setDistanceThreshold(std::atof(argv[3]));
    seg.setMaxIterations(std::atoi(argv[4]));
    seg.setProbability(0.99);
    seg.setInputCloud(cloud);
    seg.segment(inliers, coefficients);
  });
  if (coefficients.values.size() != 4) return 1;
  // SACSegmentation does not expose its iteration count: printed as 0.
  std::printf("%.6f %zu %.9f %.9f %.9f %.9f 0\n", seconds, inliers.indices.size(),
              coefficients.values[0], coefficients.values[1], coefficients.values[2],
              coefficients.values[3]);
  return 0;
}
