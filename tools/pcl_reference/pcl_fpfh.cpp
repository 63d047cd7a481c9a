// Prints PCL 1.13's FPFH and PFH histograms of sampled points of a PCD file that has normals: the
// reference tests/features/test_fpfh.cpp and test_pfh.cpp check against
// (tests/fixtures/pcl_fpfh_reference.txt, whose first line gives the command). Throwaway tool,
// not part of the cloudforge build:
//   g++ -O2 -std=c++17 tools/pcl_reference/pcl_fpfh.cpp -o pcl_fpfh \
//     $(pkg-config --cflags --libs pcl_features pcl_io pcl_kdtree pcl_search pcl_common)
//   pcl_fpfh FILE FPFH_RADIUS FPFH_EVERY PFH_RADIUS PFH_EVERY
// Prints, for every FPFH_EVERY-th point, "fpfh INDEX NEIGHBOURS v0 .. v32", and for every
// PFH_EVERY-th, "pfh INDEX NEIGHBOURS v0 .. v124" (values %.9g; NEIGHBOURS: PCL's radius search
// count, the point itself included).
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <pcl/features/fpfh.h>
#include <pcl/features/pfh.h>
#include <pcl/io/pcd_io.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

int main(int argc, char** argv) {
  if (argc != 6) {
    std::fprintf(stderr, "usage: pcl_fpfh FILE FPFH_RADIUS FPFH_EVERY PFH_RADIUS PFH_EVERY\n");
    return 2;
  }
  pcl::PointCloud<pcl::PointXYZ>::Ptr xyz(new pcl::PointCloud<pcl::PointXYZ>);
  pcl::PointCloud<pcl::Normal>::Ptr normals(new pcl::PointCloud<pcl::Normal>);
  if (pcl::io::loadPCDFile(argv[1], *xyz) != 0 || pcl::io::loadPCDFile(argv[1], *normals) != 0)
    return 1;
  const double fr = std::atof(argv[2]), pr = std::atof(argv[4]);
  const int fe = std::atoi(argv[3]), pe = std::atoi(argv[5]);
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  tree->setInputCloud(xyz);

  pcl::FPFHEstimation<pcl::PointXYZ, pcl::Normal, pcl::FPFHSignature33> fpfh;
  fpfh.setInputCloud(xyz);
  fpfh.setInputNormals(normals);
  fpfh.setSearchMethod(tree);
  fpfh.setRadiusSearch(fr);
  pcl::PointCloud<pcl::FPFHSignature33> fo;
  fpfh.compute(fo);

  pcl::PFHEstimation<pcl::PointXYZ, pcl::Normal, pcl::PFHSignature125> pfh;
  pfh.setInputCloud(xyz);
  pfh.setInputNormals(normals);
  pfh.setSearchMethod(tree);
  pfh.setRadiusSearch(pr);
  pcl::PointCloud<pcl::PFHSignature125> po;
  pfh.compute(po);

  std::printf("points %zu fpfh_radius %.9g pfh_radius %.9g\n", xyz->size(), fr, pr);
  std::vector<int> idx;
  std::vector<float> d2;
  for (std::size_t i = 0; i < xyz->size(); i += static_cast<std::size_t>(fe)) {
    const int nn = tree->radiusSearch((*xyz)[i], fr, idx, d2);
    std::printf("fpfh %zu %d", i, nn);
    for (float v : fo[i].histogram) std::printf(" %.9g", v);
    std::printf("\n");
  }
  for (std::size_t i = 0; i < xyz->size(); i += static_cast<std::size_t>(pe)) {
    const int nn = tree->radiusSearch((*xyz)[i], pr, idx, d2);
    std::printf("pfh %zu %d", i, nn);
    for (float v : po[i].histogram) std::printf(" %.9g", v);
    std::printf("\n");
  }
  return 0;
}
