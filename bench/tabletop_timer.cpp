// cloudforge's side of bench/compare_tabletop.sh: the steps of pipelines/tabletop.json as library
// calls on a scene read before timing (pass-through z [0, 1.3], voxel 0.005, RANSAC plane 0.01,
// prism over the table's convex hull [0.01, 0.5], Euclidean clusters 0.02, 100 .. 25000).
//   tabletop_timer IN RUNS [THREADS]: prints "MEDIAN_SECONDS TABLE_POINTS OBJECT_POINTS SIZE ..."
//   (the clusters' sizes, largest first); THREADS: the thread limit (0 = all cores, the default)
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "cloudforge/core/parallel.hpp"
#include "cloudforge/filters/pass_through.hpp"
#include "cloudforge/filters/voxel_grid.hpp"
#include "cloudforge/io/io.hpp"
#include "cloudforge/segmentation/euclidean_clusters.hpp"
#include "cloudforge/segmentation/polygonal_prism.hpp"
#include "cloudforge/segmentation/sample_consensus.hpp"
#include "median_time.hpp"

namespace {

using namespace cloudforge;

struct Objects {
  std::size_t table = 0, above = 0;
  std::vector<std::size_t> sizes;
};

Objects tabletop(const PointCloud& scene) {
  const PointCloud down = voxel_downsample(
      pass_through(scene, {.field = "z", .min = 0, .max = 1.3}), {.voxel_size = 0.005f});
  const SacResult plane = estimate_sample_consensus(down, {.distance_threshold = 0.01});
  PolygonalPrismOptions prism{.convex_hull = true, .height_min = 0.01, .height_max = 0.5};
  for (std::size_t i : plane.inliers) prism.polygon.push_back(down.points[i]);
  const PolygonalPrismResult above = estimate_polygonal_prism(down, prism);
  const Clusters clusters = estimate_euclidean_clusters(
      down.select(above.indices),
      {.tolerance = 0.02, .min_cluster_size = 100, .max_cluster_size = 25000});
  Objects out{plane.inliers.size(), above.indices.size(), {}};
  for (std::size_t c = 0; c < clusters.size(); ++c) out.sizes.push_back(clusters.indices[c].size());
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3 && argc != 4) {
    std::fprintf(stderr, "usage: tabletop_timer IN RUNS [THREADS]\n");
    return 2;
  }
  if (argc == 4) set_thread_limit(std::strtoul(argv[3], nullptr, 10));
  const PointCloud scene = read_point_cloud(argv[1]);
  Objects o;
  const double seconds = median_seconds(std::atoi(argv[2]), [&] { o = tabletop(scene); });
  std::printf("%.6f %zu %zu", seconds, o.table, o.above);
  for (std::size_t s : o.sizes) std::printf(" %zu", s);
  std::printf("\n");
  return 0;
}
