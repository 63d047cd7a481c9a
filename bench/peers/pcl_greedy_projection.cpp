// PCL 1.13 side of bench/compare_greedy_projection.sh, same arguments and output as
// bench/greedy_projection_timer.cpp: pcl::GreedyProjectionTriangulation<pcl::PointNormal> on
// FILE's points and normals with setMu(MU), setSearchRadius(RADIUS),
// setMaximumNearestNeighbors(K), surface angle 45, triangle angles 10 / 120 degrees, normal
// consistency off. Timed: the kd-tree build and reconstruct() into a polygon list (ours builds
// its tree inside the call too). The mesh is written to OUT (PLY). Built by the script against
// Debian's libpcl-dev; not part of the cloudforge build.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/surface/gp3.h>

#include "../median_time.hpp"

int main(int argc, char** argv) {
  if (argc < 7) return 2;
  using Cloud = pcl::PointCloud<pcl::PointNormal>;
  Cloud::Ptr cloud(new Cloud);
  if (pcl::io::loadPCDFile(argv[1], *cloud) < 0) return 1;
  std::vector<pcl::Vertices> polygons;
  const double seconds = median_seconds(std::atoi(argv[3]), [&] {
    pcl::search::KdTree<pcl::PointNormal>::Ptr tree(new pcl::search::KdTree<pcl::PointNormal>);
    tree->setInputCloud(cloud);
    pcl::GreedyProjectionTriangulation<pcl::PointNormal> gp3;
    gp3.setSearchRadius(std::atof(argv[5]));
    gp3.setMu(std::atof(argv[4]));
    gp3.setMaximumNearestNeighbors(std::atoi(argv[6]));
    gp3.setMaximumSurfaceAngle(M_PI / 4);
    gp3.setMinimumAngle(M_PI / 18);
    gp3.setMaximumAngle(2 * M_PI / 3);
    gp3.setNormalConsistency(false);
    gp3.setInputCloud(cloud);
    gp3.setSearchMethod(tree);
    polygons.clear();
    gp3.reconstruct(polygons);
  });
  pcl::PolygonMesh mesh;
  pcl::toPCLPointCloud2(*cloud, mesh.cloud);
  mesh.polygons = polygons;
  pcl::io::savePLYFileBinary(argv[2], mesh);
  std::printf("%.6f %zu\n", seconds, polygons.size());
  return 0;
}
