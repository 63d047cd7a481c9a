// cloudforge's side of bench/compare_poisson.sh: poisson_reconstruction of FILE (points and
// normals, read before timing) at DEPTH, trimmed at TRIM (0 = off), written to OUT (after
// timing); prints "MEDIAN_SECONDS TRIANGLES VERTICES OCTREE_S SOLVE_S EXTRACT_S" over RUNS runs:
//   poisson_timer FILE RUNS DEPTH TRIM OUT [THREADS]
// THREADS: the thread limit (0 = all cores, the default).
#include <cstdio>
#include <cstdlib>

#include "cloudforge/core/parallel.hpp"
#include "cloudforge/io/io.hpp"
#include "cloudforge/surface/poisson.hpp"
#include "median_time.hpp"

int main(int argc, char** argv) {
  if (argc < 6) {
    std::fprintf(stderr, "usage: poisson_timer FILE RUNS DEPTH TRIM OUT [THREADS]\n");
    return 2;
  }
  const cloudforge::PointCloud file = cloudforge::read_point_cloud(argv[1]);
  cloudforge::PointCloud cloud;
  cloud.points = file.points;
  cloud.normals = file.normals;
  if (argc > 6) cloudforge::set_thread_limit(std::strtoull(argv[6], nullptr, 10));
  const cloudforge::PoissonOptions options{.depth = std::atoi(argv[3]), .trim = std::atof(argv[4])};
  cloudforge::PoissonResult result;
  const double seconds = median_seconds(
      std::atoi(argv[2]), [&] { result = cloudforge::poisson_reconstruction(cloud, options); });
  cloudforge::write_mesh(argv[5], result.mesh);
  std::printf("%.4f %zu %zu %.4f %.4f %.4f\n", seconds, result.mesh.triangles.size(),
              result.mesh.vertices.size(), result.seconds.octree, result.seconds.solve,
              result.seconds.extract);
  for (std::size_t d = 0; d < result.nodes_per_depth.size(); ++d) {
    if (result.nodes_per_depth[d] == 0) continue;
    std::fprintf(stderr, "depth %zu: %zu cells, %zu iterations, residual %.2g\n", d,
                 result.nodes_per_depth[d], result.iterations[d], result.residuals[d]);
  }
  return 0;
}
