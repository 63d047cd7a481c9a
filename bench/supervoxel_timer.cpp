// cloudforge's side of bench/compare_supervoxels.sh, on FILE's finite points (x y z and colours,
// read before timing):
//   supervoxel_timer FILE RUNS VOXEL SEED COLOUR SPATIAL NORMAL [THREADS [PCL_RULE]]
//     prints "MEDIAN_SECONDS SUPERVOXELS LABELLED_POINTS FINITE_POINTS UNSEEDED" over RUNS runs
// THREADS: the thread limit (0 = all cores, the default). PCL_RULE 1: label_every_voxel off
// (voxels no seed reached stay unlabelled, as in PCL).
#include <cstdio>
#include <cstdlib>

#include "cloudforge/core/parallel.hpp"
#include "cloudforge/io/io.hpp"
#include "cloudforge/segmentation/supervoxels.hpp"
#include "median_time.hpp"

int main(int argc, char** argv) {
  if (argc < 8) {
    std::fprintf(stderr,
                 "usage: supervoxel_timer FILE RUNS VOXEL SEED COLOUR SPATIAL NORMAL "
                 "[THREADS [PCL_RULE]]\n");
    return 2;
  }
  const cloudforge::PointCloud file = cloudforge::read_point_cloud(argv[1]);
  cloudforge::PointCloud cloud;
  for (std::size_t i = 0; i < file.size(); ++i) {
    if (!file.points[i].allFinite()) continue;
    cloud.points.push_back(file.points[i]);
    if (file.has_colors()) cloud.colors.push_back(file.colors[i]);
  }
  cloud.set_unorganized();
  if (argc > 8) cloudforge::set_thread_limit(std::strtoull(argv[8], nullptr, 10));
  const cloudforge::SupervoxelOptions options{
      .voxel_resolution = std::atof(argv[3]),
      .seed_resolution = std::atof(argv[4]),
      .color_importance = std::atof(argv[5]),
      .spatial_importance = std::atof(argv[6]),
      .normal_importance = std::atof(argv[7]),
      .label_every_voxel = !(argc > 9 && std::atoi(argv[9]) == 1)};
  cloudforge::Supervoxels sv;
  const double seconds = median_seconds(
      std::atoi(argv[2]), [&] { sv = cloudforge::estimate_supervoxels(cloud, options); });
  std::size_t labelled = 0;
  for (const auto l : sv.clusters.labels) labelled += l >= 0;
  std::printf("%.6f %zu %zu %zu %zu\n", seconds, sv.size(), labelled, cloud.size(),
              sv.unseeded_supervoxels);
  return 0;
}
