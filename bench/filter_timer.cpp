// cloudforge's side of bench/compare_filters.sh. Every mode prints "MEDIAN_SECONDS COUNT [CHECK]"
// for N runs of one operation on the finite points of FILE (loaded once, outside the timing):
//   filter_timer voxel FILE N LEAF        voxel_downsample centroids; COUNT = voxels
//   filter_timer sor FILE N K STD         statistical_outlier_removal; COUNT = points kept
//   filter_timer ror FILE N RADIUS MIN    radius_outlier_removal; COUNT = points kept
//   filter_timer knn FILE N K             knn_all(k): tree build + the k nearest of every point;
//   COUNT =
//                                         neighbours found, CHECK = sum of their squared distances
//   filter_timer make POINTS FILE [EVERY] writes the synthetic cloud (binary PCD, x y z only), an
//                                         outlier every EVERY points (default 200, 0 = none)
// Timings include building the kd-tree, as the peers' filter calls do.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "cloudforge/filters/outliers.hpp"
#include "cloudforge/filters/voxel_grid.hpp"
#include "cloudforge/io/io.hpp"
#include "cloudforge/io/pcd/pcd.hpp"
#include "cloudforge/search/all_points_knn.hpp"
#include "cloudforge/synth/range_scanner.hpp"
#include "median_time.hpp"

namespace {

using cloudforge::PointCloud;

// The finite points only, positions only: what every side of the comparison works on.
PointCloud load_xyz(const char* path) {
  const PointCloud file = cloudforge::read_point_cloud(path);
  PointCloud cloud;
  cloud.points.reserve(file.size());
  for (const auto& p : file.points) {
    if (cloudforge::is_finite(p)) cloud.points.push_back(p);
  }
  cloud.set_unorganized();
  return cloud;
}

// Four scans of the synthetic range scanner's scene (2 mm noise) merged, every `outlier_every`-th
// point (0: none) replaced by a uniform outlier in the scene's box; the first `points` points.
int make(std::size_t points, const char* path, std::size_t outlier_every) {
  PointCloud cloud;
  const auto poses = cloudforge::sample_scene_viewpoints(4);
  for (std::size_t s = 0; s < poses.size() && cloud.size() < points; ++s) {
    const PointCloud scan = cloudforge::scan_sample_scene(
        {.width = 1600, .height = 1200, .seed = s + 1, .sensor_to_world = poses[s]});
    for (const auto& p : scan.points) {
      if (cloudforge::is_finite(p) && cloud.size() < points) cloud.points.push_back(p);
    }
  }
  if (cloud.size() < points) {
    std::fprintf(stderr, "filter_timer: the scans hold only %zu points\n", cloud.size());
    return 1;
  }
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> x(-4, 4), y(-4, 3), z(0, 2.5f);
  for (std::size_t i = 0; outlier_every > 0 && i < cloud.size(); i += outlier_every) {
    cloud.points[i] = {x(rng), y(rng), z(rng)};
  }
  cloud.set_unorganized();
  cloudforge::write_pcd(path, cloud, {.encoding = cloudforge::Encoding::Binary});
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr,
                 "usage: filter_timer voxel|sor|ror|knn FILE RUNS ARGS... | filter_timer make "
                 "POINTS FILE\n");
    return 2;
  }
  const std::string mode = argv[1];
  if (mode == "make") {
    return make(std::strtoull(argv[2], nullptr, 10), argv[3],
                argc > 4 ? std::strtoull(argv[4], nullptr, 10) : 200);
  }
  const PointCloud cloud = load_xyz(argv[2]);
  const int runs = std::atoi(argv[3]);
  const auto arg = [&](int i) { return i < argc ? std::atof(argv[i]) : 0.0; };
  std::size_t count = 0;
  double check = 0;
  double seconds = 0;
  if (mode == "voxel") {
    const cloudforge::VoxelGridOptions opt{.voxel_size = static_cast<float>(arg(4))};
    seconds =
        median_seconds(runs, [&] { count = cloudforge::voxel_downsample(cloud, opt).size(); });
  } else if (mode == "sor") {
    const cloudforge::StatisticalOutlierOptions opt{.k = std::size_t(arg(4)), .std_ratio = arg(5)};
    seconds = median_seconds(
        runs, [&] { count = cloudforge::statistical_outlier_removal(cloud, opt).size(); });
  } else if (mode == "ror") {
    const cloudforge::RadiusOutlierOptions opt{.radius = arg(4),
                                               .min_neighbors = std::size_t(arg(5))};
    seconds = median_seconds(
        runs, [&] { count = cloudforge::radius_outlier_removal(cloud, opt).size(); });
  } else if (mode == "knn") {
    cloudforge::NeighborLists lists;
    seconds = median_seconds(
        runs, [&] { lists = cloudforge::knn_all(cloud.points, std::size_t(arg(4))); });
    count = lists.items.size();
    for (const auto& n : lists.items) check += n.squared_distance;
  } else {
    std::fprintf(stderr, "filter_timer: unknown mode %s\n", mode.c_str());
    return 2;
  }
  std::printf("%.6f %zu %.6e\n", seconds, count, check);
  return 0;
}
