// PCL 1.13 side of bench/compare_clustering.sh; built by the script against Debian's libpcl-dev,
// not part of the cloudforge build.
//   pcl_clusters plane IN THRESHOLD   SACSegmentation (RANSAC plane, 1000 iterations,
//       coefficients refined) on IN's finite points: prints "a b c d inliers"
//   pcl_clusters table IN OUT A B C D T   the table removed by a fixed plane: IN's finite points
//       with |a x + b y + c z + d| > T (in double, as tests/segmentation does) go to OUT (binary
//       PCD, x y z, in file order); prints their count
//   pcl_clusters euclidean IN RUNS TOL MIN MAX OUT   EuclideanClusterExtraction (kd-tree build
//       included) timed; prints "MEDIAN_SECONDS CLUSTERS", writes one line of sorted indices per
//       cluster to OUT
// PCL's Euclidean clustering is single-threaded.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <pcl/ModelCoefficients.h>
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

static int fit_plane(const char* in, double threshold) {
  const Cloud::Ptr cloud = read_finite(in);
  pcl::SACSegmentation<pcl::PointXYZ> seg;
  seg.setOptimizeCoefficients(true);
  seg.setModelType(pcl::SACMODEL_PLANE);
  seg.setMethodType(pcl::SAC_RANSAC);
  seg.setMaxIterations(1000);
  seg.setDistanceThreshold(threshold);
  seg.setInputCloud(cloud);
  pcl::PointIndices inliers;
  pcl::ModelCoefficients plane;
  seg.segment(inliers, plane);
  std::printf("%.6f %.6f %.6f %.6f %zu\n", plane.values[0], plane.values[1], plane.values[2],
              plane.values[3], inliers.indices.size());
  return 0;
}

static int remove_table(char** argv) {
  const Cloud::Ptr cloud = read_finite(argv[2]);
  const double a = std::atof(argv[4]), b = std::atof(argv[5]), c = std::atof(argv[6]),
               d = std::atof(argv[7]), t = std::atof(argv[8]);
  Cloud rest;
  for (const auto& p : *cloud) {
    if (std::abs(a * p.x + b * p.y + c * p.z + d) > t) rest.push_back(p);
  }
  pcl::io::savePCDFileBinary(argv[3], rest);
  std::printf("%zu\n", rest.size());
  return 0;
}

int main(int argc, char** argv) {
  if (argc < 4) return 2;
  const std::string mode = argv[1];
  if (mode == "plane") return fit_plane(argv[2], std::atof(argv[3]));
  if (mode == "table" && argc == 9) return remove_table(argv);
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
