// PCL 1.13 side of bench/compare_clustering.sh; built by the script against Debian's libpcl-dev,
// not part of the cloudforge build.
//   pcl_clusters table IN OUT THRESHOLD   the table removed: SACSegmentation (RANSAC plane,
//       1000 iterations, coefficients refined) on IN's finite points; its outliers go to OUT
//       (binary PCD, x y z), the plane and the counts to stdout
//   pcl_clusters euclidean IN RUNS TOL MIN MAX OUT   EuclideanClusterExtraction (kd-tree build
//       included) timed; prints "MEDIAN_SECONDS CLUSTERS", writes one line of sorted indices per
//       cluster to OUT
// PCL's Euclidean clustering is single-threaded.
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <pcl/ModelCoefficients.h>
#include <pcl/filters/extract_indices.h>
#include <pcl/filters/filter.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/sac_segmentation.h>

#include "../median_time.hpp"

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

static Cloud::Ptr read_finite(const char* path) {
  Cloud file;
  if (pcl::io::loadPCDFile(path, file) < 0) std::exit(1);
  Cloud::Ptr cloud(new Cloud);
  pcl::Indices kept;
  pcl::removeNaNFromPointCloud(file, *cloud, kept);
  return cloud;
}

static int remove_table(const char* in, const char* out, double threshold) {
  const Cloud::Ptr cloud = read_finite(in);
  pcl::SACSegmentation<pcl::PointXYZ> seg;
  seg.setOptimizeCoefficients(true);
  seg.setModelType(pcl::SACMODEL_PLANE);
  seg.setMethodType(pcl::SAC_RANSAC);
  seg.setMaxIterations(1000);
  seg.setDistanceThreshold(threshold);
  seg.setInputCloud(cloud);
  pcl::PointIndices::Ptr inliers(new pcl::PointIndices);
  pcl::ModelCoefficients plane;
  seg.segment(*inliers, plane);
  pcl::ExtractIndices<pcl::PointXYZ> extract;
  extract.setInputCloud(cloud);
  extract.setIndices(inliers);
  extract.setNegative(true);
  Cloud rest;
  extract.filter(rest);
  pcl::io::savePCDFileBinary(out, rest);
  std::printf("plane %.6f %.6f %.6f %.6f finite %zu table %zu kept %zu\n", plane.values[0],
              plane.values[1], plane.values[2], plane.values[3], cloud->size(),
              inliers->indices.size(), rest.size());
  return 0;
}

int main(int argc, char** argv) {
  if (argc < 5) return 2;
  const std::string mode = argv[1];
  if (mode == "table") return remove_table(argv[2], argv[3], std::atof(argv[4]));
  if (mode != "euclidean" || argc < 8) return 2;
  const Cloud::Ptr cloud = read_finite(argv[2]);
  std::vector<pcl::PointIndices> clusters;
  const double seconds = median_seconds(std::atoi(argv[3]), [&] {
    pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
    pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
    ec.setClusterTolerance(std::atof(argv[4]));
    ec.setMinClusterSize(std::atoi(argv[5]));
    ec.setMaxClusterSize(std::atoi(argv[6]));
    ec.setSearchMethod(tree);
    ec.setInputCloud(cloud);
    clusters.clear();
    ec.extract(clusters);
  });
  FILE* f = std::fopen(argv[7], "w");
  if (!f) return 1;
  for (const auto& c : clusters) {
    for (std::size_t k = 0; k < c.indices.size(); ++k) {
      std::fprintf(f, k ? " %d" : "%d", c.indices[k]);
    }
    std::fprintf(f, "\n");
  }
  std::fclose(f);
  std::printf("%.6f %zu\n", seconds, clusters.size());
  return 0;
}
