// PCL 1.13's VoxelGrid on the same inputs as cloudforge's voxel_downsample: the voxel counts that
// tests/fixtures/pcl_voxel_counts.txt records, and PCL's time for the benchmark comparison.
// Throwaway tool, not part of the cloudforge build; the fixture's header gives the command.
//
// Usage:
//   pcl_voxel_counts count FILE LEAF...       voxel count of FILE (PointXYZ) for each leaf size
//   pcl_voxel_counts time-file FILE LEAF RUNS  median milliseconds of VoxelGrid<PointXYZRGBA>
//   pcl_voxel_counts time-random N LEAF RUNS   median milliseconds of VoxelGrid<PointXYZ> on N
//                                              points uniform in [-50, 50)^3 drawn exactly as
//                                              bench/bench_filters_geometric.cpp draws them
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include <pcl/filters/voxel_grid.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

namespace {

template <typename PointT>
std::size_t voxel_count(const typename pcl::PointCloud<PointT>::Ptr& cloud, float leaf) {
  pcl::VoxelGrid<PointT> grid;
  grid.setInputCloud(cloud);
  grid.setLeafSize(leaf, leaf, leaf);
  pcl::PointCloud<PointT> out;
  grid.filter(out);
  return out.size();
}

// Median (and, through `fastest`, minimum) milliseconds of `runs` filter calls.
template <typename PointT>
double median_ms(const typename pcl::PointCloud<PointT>::Ptr& cloud, float leaf, int runs,
                 std::size_t& count, double& fastest) {
  std::vector<double> ms;
  for (int r = 0; r < runs; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    count = voxel_count<PointT>(cloud, leaf);
    const auto t1 = std::chrono::steady_clock::now();
    ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
  }
  std::sort(ms.begin(), ms.end());
  fastest = ms.front();
  return ms[ms.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: see the comment at the top of pcl_voxel_counts.cpp\n");
    return 2;
  }
  const std::string mode = argv[1];
  if (mode == "count") {
    pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
    if (pcl::io::loadPCDFile(argv[2], *cloud) != 0) return 1;
    for (int a = 3; a < argc; ++a) {
      const float leaf = std::strtof(argv[a], nullptr);
      std::printf("leaf %s count %zu\n", argv[a], voxel_count<pcl::PointXYZ>(cloud, leaf));
    }
    return 0;
  }
  if (argc < 5) return 2;
  const float leaf = std::strtof(argv[3], nullptr);
  const int runs = std::atoi(argv[4]);
  std::size_t count = 0;
  double fastest = 0;
  if (mode == "time-file") {
    pcl::PointCloud<pcl::PointXYZRGBA>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZRGBA>);
    if (pcl::io::loadPCDFile(argv[2], *cloud) != 0) return 1;
    const double ms = median_ms<pcl::PointXYZRGBA>(cloud, leaf, runs, count, fastest);
    std::printf("%.3f ms (median of %d, min %.3f), %zu voxels\n", ms, runs, fastest, count);
    return 0;
  }
  if (mode == "time-random") {
    const std::size_t n = std::strtoull(argv[2], nullptr, 10);
    pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
    cloud->resize(n);
    std::mt19937 rng(1);
    std::uniform_real_distribution<float> u(-50.0f, 50.0f);
    for (auto& p : *cloud) {
      p.x = u(rng);
      p.y = u(rng);
      p.z = u(rng);
    }
    const double ms = median_ms<pcl::PointXYZ>(cloud, leaf, runs, count, fastest);
    std::printf("%.3f ms (median of %d, min %.3f), %zu voxels\n", ms, runs, fastest, count);
    return 0;
  }
  return 2;
}
