// PCL 1.13 side of bench/compare_filters.sh; same modes and output as bench/filter_timer.cpp
// ("MEDIAN_SECONDS COUNT [CHECK]" over N runs on FILE's finite points as pcl::PointXYZ):
//   pcl_filters voxel FILE N LEAF | sor FILE N K STD | ror FILE N RADIUS MIN | knn FILE N K
// Built by the script against Debian's libpcl-dev with OpenMP; not part of the cloudforge build.
// PCL's filters are single-threaded (there is no OMP variant of these three); the k-nearest loop
// runs over every point with OpenMP (KdTreeFLANN queries are thread-safe).
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <pcl/filters/filter.h>
#include <pcl/filters/radius_outlier_removal.h>
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/io/pcd_io.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>

#include "../median_time.hpp"

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

int main(int argc, char** argv) {
  if (argc < 5) return 2;
  const std::string mode = argv[1];
  Cloud::Ptr cloud(new Cloud);
  {
    Cloud file;
    if (pcl::io::loadPCDFile(argv[2], file) < 0) return 1;
    pcl::Indices finite;
    pcl::removeNaNFromPointCloud(file, *cloud, finite);  // dense: RadiusOutlierRemoval's kNN path
  }
  const int runs = std::atoi(argv[3]);
  const double a = std::atof(argv[4]), b = argc > 5 ? std::atof(argv[5]) : 0.0;
  std::size_t count = 0;
  double check = 0, seconds = 0;
  if (mode == "voxel") {
    seconds = median_seconds(runs, [&] {
      pcl::VoxelGrid<pcl::PointXYZ> grid;
      grid.setInputCloud(cloud);
      grid.setLeafSize(float(a), float(a), float(a));
      Cloud out;
      grid.filter(out);
      count = out.size();
    });
  } else if (mode == "sor") {
    seconds = median_seconds(runs, [&] {
      pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor;
      sor.setInputCloud(cloud);
      sor.setMeanK(int(a));
      sor.setStddevMulThresh(b);
      Cloud out;
      sor.filter(out);
      count = out.size();
    });
  } else if (mode == "ror") {
    seconds = median_seconds(runs, [&] {
      pcl::RadiusOutlierRemoval<pcl::PointXYZ> ror;
      ror.setInputCloud(cloud);
      ror.setRadiusSearch(a);
      ror.setMinNeighborsInRadius(int(b));
      Cloud out;
      ror.filter(out);
      count = out.size();
    });
  } else if (mode == "knn") {
    const int k = int(a);
    const std::size_t n = cloud->size();
    std::vector<int> ids(n * std::size_t(k));
    std::vector<float> d2(n * std::size_t(k));
    std::vector<int> found(n);
    seconds = median_seconds(runs, [&] {
      pcl::KdTreeFLANN<pcl::PointXYZ> tree;
      tree.setInputCloud(cloud);
#pragma omp parallel
      {
        pcl::Indices i_buf(static_cast<std::size_t>(k));
        std::vector<float> d_buf(static_cast<std::size_t>(k));
#pragma omp for schedule(dynamic, 1024)
        for (std::ptrdiff_t q = 0; q < std::ptrdiff_t(n); ++q) {
          const int got = tree.nearestKSearch((*cloud)[std::size_t(q)], k, i_buf, d_buf);
          found[std::size_t(q)] = got;
          std::copy(i_buf.begin(), i_buf.begin() + got, ids.begin() + q * k);
          std::copy(d_buf.begin(), d_buf.begin() + got, d2.begin() + q * k);
        }
      }
    });
    for (std::size_t q = 0; q < n; ++q) {
      count += std::size_t(found[q]);
      for (int j = 0; j < found[q]; ++j) check += d2[q * std::size_t(k) + std::size_t(j)];
    }
  } else {
    return 2;
  }
  std::printf("%.6f %zu %.6e\n", seconds, count, check);
  return 0;
}
