// cloudforge's side of bench/compare_organized_mesh.sh: organized_fast_mesh (adaptive cut) on
// FILE's points (x y z only, as the peer's pcl::PointXYZ; read before timing) and prints
// "MEDIAN_SECONDS FACES CHECKSUM" over RUNS runs (bench/face_checksum.hpp):
//   organized_mesh_timer FILE RUNS ANGLE_DEG A B C [THREADS]
// ANGLE_DEG: the shadow angle (0 = off); A B C: the edge-length limit a + b d + c d^2 (all 0 =
// off); THREADS: the thread limit (0 = all cores, the default). The timing covers the whole call:
// faces, compaction to the used pixels and their vertices.
#include <cstdio>
#include <cstdlib>

#include "cloudforge/core/parallel.hpp"
#include "cloudforge/io/io.hpp"
#include "cloudforge/surface/organized_mesh.hpp"
#include "face_checksum.hpp"
#include "median_time.hpp"

int main(int argc, char** argv) {
  if (argc < 7) {
    std::fprintf(stderr, "usage: organized_mesh_timer FILE RUNS ANGLE_DEG A B C [THREADS]\n");
    return 2;
  }
  const cloudforge::PointCloud file = cloudforge::read_point_cloud(argv[1]);
  cloudforge::PointCloud cloud;
  cloud.points = file.points;
  cloud.width = file.width;
  cloud.height = file.height;
  cloud.sensor_pose = file.sensor_pose;
  if (argc > 7) cloudforge::set_thread_limit(std::strtoull(argv[7], nullptr, 10));
  const cloudforge::OrganizedMeshOptions options{.max_edge_length = std::atof(argv[4]),
                                                 .max_edge_length_per_depth = std::atof(argv[5]),
                                                 .max_edge_length_per_depth2 = std::atof(argv[6]),
                                                 .shadow_angle_deg = std::atof(argv[3])};
  cloudforge::OrganizedMeshResult result;
  const double seconds = median_seconds(
      std::atoi(argv[2]), [&] { result = cloudforge::organized_fast_mesh(cloud, options); });
  std::uint64_t sum = 0;
  for (const auto& f : result.mesh.triangles) {
    sum += face_hash(result.vertex_pixels[f[0]], result.vertex_pixels[f[1]],
                     result.vertex_pixels[f[2]]);
  }
  std::printf("%.6f %zu %llu\n", seconds, result.mesh.triangles.size(),
              static_cast<unsigned long long>(sum));
  return 0;
}
