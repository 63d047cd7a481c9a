// cloudforge's side of bench/compare_greedy_projection.sh: greedy_projection on FILE's points and
// normals (read before timing), the median time over RUNS runs, and the mesh written to OUT:
//   greedy_projection_timer FILE OUT RUNS MU RADIUS K [THREADS]
// MU: the nearest-neighbour multiplier; RADIUS: the search radius (metres, the longest edge); K:
// the neighbours per point; surface angle 45, triangle angles 10 / 120 degrees, normal
// consistency off (PCL's defaults). THREADS: the thread limit (0 = all cores, the default).
// Prints "MEDIAN_SECONDS TRIANGLES".
#include <cstdio>
#include <cstdlib>

#include "cloudforge/core/parallel.hpp"
#include "cloudforge/io/io.hpp"
#include "cloudforge/surface/greedy_projection.hpp"
#include "median_time.hpp"

int main(int argc, char** argv) {
  if (argc < 7) {
    std::fprintf(stderr, "usage: greedy_projection_timer FILE OUT RUNS MU RADIUS K [THREADS]\n");
    return 2;
  }
  const cloudforge::PointCloud file = cloudforge::read_point_cloud(argv[1]);
  cloudforge::PointCloud cloud;
  cloud.points = file.points;
  cloud.normals = file.normals;
  cloud.set_unorganized();
  if (argc > 7) cloudforge::set_thread_limit(std::strtoull(argv[7], nullptr, 10));
  const cloudforge::GreedyProjectionOptions options{
      .mu = std::atof(argv[4]),
      .search_radius = std::atof(argv[5]),
      .maximum_nearest_neighbors = std::strtoull(argv[6], nullptr, 10)};
  cloudforge::GreedyProjectionResult result;
  const double seconds = median_seconds(
      std::atoi(argv[3]), [&] { result = cloudforge::greedy_projection(cloud, options); });
  cloudforge::write_mesh(argv[2], result.mesh);
  std::printf("%.6f %zu\n", seconds, result.mesh.triangles.size());
  return 0;
}
