// PCL 1.13 side of bench/compare_organized_mesh.sh, same arguments and output as
// bench/organized_mesh_timer.cpp: pcl::OrganizedFastMesh<pcl::PointXYZ> with
// TRIANGLE_ADAPTIVE_CUT, triangle pixel size 1, useDepthAsDistance (the edge limit's d is the
// larger depth, as ours), setAngleTolerance(ANGLE) (or < 0: off) and setMaxEdgeLength(A, B, C)
// (unset when all 0). Timed: reconstruct() into a polygon list, its cheapest output (no mesh
// cloud). Built by the script against Debian's libpcl-dev; not part of the cloudforge build.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include <pcl/common/angles.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>
#include <pcl/surface/organized_fast_mesh.h>

#include "../face_checksum.hpp"
#include "../median_time.hpp"

int main(int argc, char** argv) {
  if (argc < 7) return 2;
  using Cloud = pcl::PointCloud<pcl::PointXYZ>;
  Cloud::Ptr cloud(new Cloud);
  if (pcl::io::loadPCDFile(argv[1], *cloud) < 0) return 1;
  const float angle = float(std::atof(argv[3]));
  const float a = float(std::atof(argv[4])), b = float(std::atof(argv[5])),
              c = float(std::atof(argv[6]));
  std::vector<pcl::Vertices> polygons;
  const double seconds = median_seconds(std::atoi(argv[2]), [&] {
    pcl::OrganizedFastMesh<pcl::PointXYZ> ofm;
    ofm.setInputCloud(cloud);
    ofm.setTriangulationType(pcl::OrganizedFastMesh<pcl::PointXYZ>::TRIANGLE_ADAPTIVE_CUT);
    ofm.setTrianglePixelSize(1);
    ofm.useDepthAsDistance(true);
    ofm.setAngleTolerance(angle > 0 ? pcl::deg2rad(angle) : -1.0f);
    if (a + b + c > 0) {
      ofm.setMaxEdgeLength(a, b, c);
    } else {
      ofm.unsetMaxEdgeLength();
    }
    polygons.clear();
    ofm.reconstruct(polygons);
  });
  unsigned long long sum = 0;
  for (const auto& p : polygons) sum += face_hash(p.vertices[0], p.vertices[1], p.vertices[2]);
  std::printf("%.6f %zu %llu\n", seconds, polygons.size(), sum);
  return 0;
}
