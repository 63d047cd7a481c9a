// PCL 1.13 side of bench/compare_io.sh: median seconds of N loads of FILE as pcl::PointXYZ.
// Built by the script against Debian's libpcl-dev; not part of the cloudforge build.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

int main(int argc, char** argv) {
  if (argc < 3) return 2;
  const std::string file = argv[1];
  const int runs = std::atoi(argv[2]);
  const bool ply = file.size() > 4 && file.substr(file.size() - 4) == ".ply";
  std::vector<double> t;
  std::size_t points = 0;
  for (int i = 0; i < runs; ++i) {
    pcl::PointCloud<pcl::PointXYZ> cloud;
    const auto start = std::chrono::steady_clock::now();
    const int rc = ply ? pcl::io::loadPLYFile(file, cloud) : pcl::io::loadPCDFile(file, cloud);
    t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    if (rc < 0) return 1;
    points = cloud.size();
  }
  std::sort(t.begin(), t.end());
  std::printf("%.6f %zu\n", t[t.size() / 2], points);
  return 0;
}
