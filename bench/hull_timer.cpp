// cloudforge's side of bench/compare_hulls.sh: convex_hull or alpha_hull of FILE's finite points
// (x y z only, read and filtered before timing) and prints "MEDIAN_SECONDS FACES VERTICES AREA
// VOLUME CHECKSUM" over RUNS runs:
//   hull_timer FILE RUNS convex|concave DIMENSION [ALPHA [SHEETS]]
// SHEETS: 1 = AlphaHullOptions::include_sheets (PCL ConcaveHull's 3D output), the default.
// FACES: triangles (3D) or boundary-loop vertices (2D); CHECKSUM: an order-free sum over the
// faces of a hash of their sorted input indices (bench/face_checksum.hpp), 3D only.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "cloudforge/io/io.hpp"
#include "cloudforge/surface/hulls.hpp"
#include "face_checksum.hpp"
#include "median_time.hpp"

int main(int argc, char** argv) {
  if (argc < 5) {
    std::fprintf(stderr, "usage: hull_timer FILE RUNS convex|concave DIMENSION [ALPHA [SHEETS]]\n");
    return 2;
  }
  const cloudforge::PointCloud file = cloudforge::read_point_cloud(argv[1]);
  std::vector<Eigen::Vector3f> points;
  for (const auto& p : file.points) {
    if (cloudforge::is_finite(p)) points.push_back(p);
  }
  const bool convex = std::string(argv[3]) == "convex";
  const int dimension = std::atoi(argv[4]);
  const double alpha = argc > 5 ? std::atof(argv[5]) : 0;
  const bool sheets = argc > 6 ? std::atoi(argv[6]) != 0 : true;
  cloudforge::HullResult hull;
  const double seconds = median_seconds(std::atoi(argv[2]), [&] {
    hull = convex ? cloudforge::convex_hull(points, {.dimension = dimension})
                  : cloudforge::alpha_hull(
                        points, {.alpha = alpha, .dimension = dimension, .include_sheets = sheets});
  });
  std::uint64_t sum = 0;
  std::size_t faces = hull.mesh.triangles.size();
  if (dimension == 3) {
    for (const auto& t : hull.mesh.triangles) {
      std::uint32_t v[3] = {hull.input_indices[t[0]], hull.input_indices[t[1]],
                            hull.input_indices[t[2]]};
      std::sort(v, v + 3);
      sum += face_hash(v[0], v[1], v[2]);
    }
  } else {
    faces = 0;
    for (const auto& loop : hull.polygons) faces += loop.size();
  }
  std::printf("%.6f %zu %zu %.9g %.9g %llu\n", seconds, faces, hull.mesh.vertices.size(), hull.area,
              hull.volume, static_cast<unsigned long long>(sum));
  return 0;
}
