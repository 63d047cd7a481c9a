// PCL 1.13 side of bench/compare_hulls.sh, same arguments and output as bench/hull_timer.cpp:
// pcl::ConvexHull<pcl::PointXYZ> (setComputeAreaVolume(true): Qhull's FA) or
// pcl::ConcaveHull<pcl::PointXYZ> (setAlpha, setKeepInformation for the input indices) with
// setDimension(D), on FILE's finite points (removeNaNFromPointCloud before timing). Timed:
// reconstruct(points, polygons). The concave hull's area is summed from its triangles (3D) or
// its polygons' Newell areas (2D) after timing; PCL gives no concave volume (printed as 0).
// Built by the script against Debian's libpcl-dev; not part of the cloudforge build.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <pcl/filters/filter.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>
#include <pcl/surface/concave_hull.h>
#include <pcl/surface/convex_hull.h>

#include "../face_checksum.hpp"
#include "../median_time.hpp"

int main(int argc, char** argv) {
  if (argc < 5) return 2;
  using Cloud = pcl::PointCloud<pcl::PointXYZ>;
  Cloud::Ptr file(new Cloud), cloud(new Cloud);
  if (pcl::io::loadPCDFile(argv[1], *file) < 0) return 1;
  pcl::Indices kept;
  file->is_dense = false;
  pcl::removeNaNFromPointCloud(*file, *cloud, kept);
  const bool convex = std::string(argv[3]) == "convex";
  const int dimension = std::atoi(argv[4]);
  const double alpha = argc > 5 ? std::atof(argv[5]) : 0;
  Cloud hull_points;
  std::vector<pcl::Vertices> polygons;
  pcl::PointIndices hull_indices;
  double area = 0, volume = 0;
  const double seconds = median_seconds(std::atoi(argv[2]), [&] {
    polygons.clear();
    if (convex) {
      pcl::ConvexHull<pcl::PointXYZ> hull;
      hull.setInputCloud(cloud);
      hull.setDimension(dimension);
      hull.setComputeAreaVolume(true);
      hull.reconstruct(hull_points, polygons);
      hull.getHullPointIndices(hull_indices);
      area = hull.getTotalArea();
      volume = hull.getTotalVolume();
    } else {
      pcl::ConcaveHull<pcl::PointXYZ> hull;
      hull.setInputCloud(cloud);
      hull.setAlpha(alpha);
      hull.setDimension(dimension);
      hull.setKeepInformation(true);
      hull.reconstruct(hull_points, polygons);
      hull.getHullPointIndices(hull_indices);
    }
  });
  const auto at = [&](std::uint32_t v) { return hull_points[v].getVector3fMap().cast<double>(); };
  std::size_t faces = polygons.size();
  std::uint64_t sum = 0;
  if (dimension == 3) {
    for (const auto& p : polygons) {
      std::uint32_t v[3];
      for (int k = 0; k < 3; ++k) v[k] = std::uint32_t(hull_indices.indices[p.vertices[k]]);
      std::sort(v, v + 3);
      sum += face_hash(v[0], v[1], v[2]);
      if (!convex)
        area += 0.5 * (at(p.vertices[1]) - at(p.vertices[0]))
                          .cross(at(p.vertices[2]) - at(p.vertices[0]))
                          .norm();
    }
  } else {
    faces = 0;
    if (!convex) area = 0;
    for (const auto& p : polygons) {
      faces += p.vertices.size();
      Eigen::Vector3d newell = Eigen::Vector3d::Zero();
      for (std::size_t i = 0; i < p.vertices.size(); ++i) {
        newell += at(p.vertices[i]).cross(at(p.vertices[(i + 1) % p.vertices.size()]));
      }
      if (!convex) area += 0.5 * newell.norm();
    }
  }
  std::printf("%.6f %zu %zu %.9g %.9g %llu\n", seconds, faces, hull_points.size(), area, volume,
              static_cast<unsigned long long>(sum));
  return 0;
}
