// PCL 1.13's side of bench/compare_features.sh, on the same files as cloudforge's bench_features:
//   pcl_features normals FILE K RUNS OUT.f32   median s of NormalEstimationOMP (all threads, kNN)
//   pcl_features integral FILE RUNS OUT.f32 [SMOOTHING]
//                                              median s of IntegralImageNormalEstimation
//                                              (COVARIANCE_MATRIX, NormalSmoothingSize SMOOTHING,
//                                              default 10, depth change 0.02)
//   pcl_features fpfh FILE RADIUS RUNS         median s of FPFHEstimationOMP (the file's normals)
// Times include building the search tree; normals are written as float32 triples.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <pcl/features/fpfh_omp.h>
#include <pcl/features/integral_image_normal.h>
#include <pcl/features/normal_3d_omp.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include "../median_time.hpp"

void write_f32(const char* path, const pcl::PointCloud<pcl::Normal>& n) {
  std::ofstream out(path, std::ios::binary);
  for (const auto& p : n) out.write(reinterpret_cast<const char*>(p.normal), 3 * sizeof(float));
}

int main(int argc, char** argv) {
  if (argc < 2) return 2;
  const std::string mode = argv[1];
  const unsigned threads = std::thread::hardware_concurrency();
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  if (argc < 3 || pcl::io::loadPCDFile(argv[2], *cloud) != 0) return 1;
  pcl::PointCloud<pcl::Normal>::Ptr normals(new pcl::PointCloud<pcl::Normal>);
  if (mode == "normals" && argc == 6) {
    const double s = median_seconds(std::atoi(argv[4]), [&] {
      pcl::NormalEstimationOMP<pcl::PointXYZ, pcl::Normal> ne(threads);
      ne.setInputCloud(cloud);
      ne.setSearchMethod(
          pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>));
      ne.setKSearch(std::atoi(argv[3]));
      ne.compute(*normals);
    });
    std::printf("%.6f\n", s);
    write_f32(argv[5], *normals);
    return 0;
  }
  if (mode == "integral" && (argc == 5 || argc == 6)) {
    // PCL's window is int(SMOOTHING) pixels wide from x - int(SMOOTHING) / 2: 10 gives 10 x 10
    // (x - 5 .. x + 4), 11 gives 11 x 11 centred (our half width 5).
    const float smoothing = argc == 6 ? std::strtof(argv[5], nullptr) : 10.0f;
    const double s = median_seconds(std::atoi(argv[3]), [&] {
      pcl::IntegralImageNormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
      ne.setNormalEstimationMethod(ne.COVARIANCE_MATRIX);
      ne.setMaxDepthChangeFactor(0.02f);
      ne.setNormalSmoothingSize(smoothing);
      ne.setInputCloud(cloud);
      ne.compute(*normals);
    });
    std::printf("%.6f\n", s);
    write_f32(argv[4], *normals);
    return 0;
  }
  if (mode == "fpfh" && argc == 5) {
    if (pcl::io::loadPCDFile(argv[2], *normals) != 0) return 1;
    pcl::PointCloud<pcl::FPFHSignature33> out;
    const double s = median_seconds(std::atoi(argv[4]), [&] {
      pcl::FPFHEstimationOMP<pcl::PointXYZ, pcl::Normal, pcl::FPFHSignature33> f(threads);
      f.setInputCloud(cloud);
      f.setInputNormals(normals);
      f.setSearchMethod(
          pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>));
      f.setRadiusSearch(std::atof(argv[3]));
      f.compute(out);
    });
    std::printf("%.6f\n", s);
    return 0;
  }
  std::fprintf(stderr, "pcl_features: bad arguments\n");
  return 2;
}
