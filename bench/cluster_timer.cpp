// cloudforge's side of bench/compare_clustering.sh, on FILE's finite points (x y z only, read
// before timing):
//   cluster_timer euclidean FILE RUNS TOL MIN MAX OUT [THREADS]
//   cluster_timer dbscan FILE RUNS EPS MIN_POINTS OUT [THREADS]
//     print "MEDIAN_SECONDS CLUSTERS" over RUNS runs; OUT gets one line of sorted indices per
//     cluster (euclidean, PCL's peer format) or one label per line (dbscan, Open3D's)
//   cluster_timer dbscan-mesh MESH COUNT EPS MIN_POINTS
//     DBSCAN once on COUNT points sampled from MESH (seed 1); prints "SECONDS CLUSTERS NOISE"
//     (run it under /usr/bin/time -v for the peak memory)
// THREADS: the thread limit (0 = all cores, the default).
#include <cstdio>
#include <cstdlib>
#include <string>

#include "cloudforge/core/parallel.hpp"
#include "cloudforge/io/io.hpp"
#include "cloudforge/segmentation/dbscan.hpp"
#include "cloudforge/segmentation/euclidean_clusters.hpp"
#include "cloudforge/synth/mesh_sampling.hpp"
#include "median_time.hpp"

namespace {

cloudforge::PointCloud finite_points(const char* path) {
  const cloudforge::PointCloud file = cloudforge::read_point_cloud(path);
  cloudforge::PointCloud cloud;
  for (const auto& p : file.points) {
    if (p.allFinite()) cloud.points.push_back(p);
  }
  cloud.set_unorganized();
  return cloud;
}

int dbscan_mesh(char** argv) {
  const cloudforge::TriangleMesh mesh = cloudforge::read_mesh(argv[2]);
  cloudforge::PointCloud cloud;
  cloud.points =
      cloudforge::sample_mesh_surface(mesh, std::strtoull(argv[3], nullptr, 10), 1).points;
  cloud.set_unorganized();
  cloudforge::Clusters c;
  const double seconds = median_seconds(1, [&] {
    c = cloudforge::estimate_dbscan(
        cloud, {.eps = std::atof(argv[4]), .min_points = std::strtoull(argv[5], nullptr, 10)});
  });
  std::size_t noise = 0;
  for (const auto l : c.labels) noise += l < 0;
  std::printf("%.6f %zu %zu\n", seconds, c.size(), noise);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "";
  if (mode == "dbscan-mesh" && argc == 6) return dbscan_mesh(argv);
  const bool euclidean = mode == "euclidean" && argc >= 8;
  if (!euclidean && !(mode == "dbscan" && argc >= 7)) {
    std::fprintf(stderr,
                 "usage: cluster_timer euclidean FILE RUNS TOL MIN MAX OUT [THREADS]\n"
                 "       cluster_timer dbscan FILE RUNS EPS MIN_POINTS OUT [THREADS]\n"
                 "       cluster_timer dbscan-mesh MESH COUNT EPS MIN_POINTS\n");
    return 2;
  }
  const cloudforge::PointCloud cloud = finite_points(argv[2]);
  const int out_arg = euclidean ? 7 : 6;
  if (argc > out_arg + 1)
    cloudforge::set_thread_limit(std::strtoull(argv[out_arg + 1], nullptr, 10));
  cloudforge::Clusters c;
  const double seconds = median_seconds(std::atoi(argv[3]), [&] {
    if (euclidean) {
      c = cloudforge::estimate_euclidean_clusters(
          cloud, {.tolerance = std::atof(argv[4]),
                  .min_cluster_size = std::strtoull(argv[5], nullptr, 10),
                  .max_cluster_size = std::strtoull(argv[6], nullptr, 10)});
    } else {
      c = cloudforge::estimate_dbscan(
          cloud, {.eps = std::atof(argv[4]), .min_points = std::strtoull(argv[5], nullptr, 10)});
    }
  });
  FILE* f = std::fopen(argv[out_arg], "w");
  if (!f) return 1;
  if (euclidean) {
    for (const auto& list : c.indices) {
      for (std::size_t k = 0; k < list.size(); ++k) std::fprintf(f, k ? " %zu" : "%zu", list[k]);
      std::fprintf(f, "\n");
    }
  } else {
    for (const auto l : c.labels) std::fprintf(f, "%d\n", l);
  }
  std::fclose(f);
  std::printf("%.6f %zu\n", seconds, c.size());
  return 0;
}
