// cloudforge's side of bench/compare_region_growing.sh (the peer: bench/peers/pcl_region_growing
// .cpp, same arguments and output). Each mode reads FILE before timing, prints one line
//   "MEDIAN_SECONDS SEGMENTS PREP_SECONDS" over RUNS runs
// and writes one line of sorted point indices per segment to OUT.
//   region_growing_timer smooth FILE RUNS K ANGLE_DEG CURVATURE MIN MAX OUT [NORMALS] [THREADS]
//     estimate_region_growing on FILE's finite points (x y z, file order). Normals and curvature
//     (add_normals, k = K nearest, the point included) are computed before the timing and timed
//     on their own (PREP_SECONDS); the timed call covers the kd-tree, the K-nearest lists and the
//     growing, as PCL's extract(). NORMALS (optional, "-" = none): our normals and curvature as
//     float32 nx ny nz curvature per point, for the peer to grow on.
//   region_growing_timer color FILE RUNS POINT_COLOR REGION_COLOR DISTANCE K REGION_K MIN MAX OUT
//       [THREADS]
//     estimate_color_region_growing on FILE's finite points with their colours; PREP_SECONDS 0.
//   region_growing_timer planes FILE RUNS MIN_INLIERS ANGLE_DEG DISTANCE MAX_CURVATURE SMOOTHING
//       DEPTH_CHANGE OUT [NORMALS] [THREADS]
//     segment_organized_planes on FILE as organized x y z (VIEWPOINT kept). The timed call takes
//     the cloud without normals, so it covers the integral-image normals (covariance method,
//     SMOOTHING pixels, max depth change factor DEPTH_CHANGE) and the segmentation with its
//     boundaries; PREP_SECONDS is the segmentation alone on precomputed normals. NORMALS: those
//     normals (and curvature) per pixel as above.
// THREADS: the thread limit (0 = all cores, the default).
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "cloudforge/core/parallel.hpp"
#include "cloudforge/features/integral_normals.hpp"
#include "cloudforge/features/normals.hpp"
#include "cloudforge/io/io.hpp"
#include "cloudforge/segmentation/organized_planes.hpp"
#include "cloudforge/segmentation/region_growing.hpp"
#include "median_time.hpp"

namespace {

using cloudforge::PointCloud;

std::size_t size_arg(const char* s) {
  return std::strtoull(s, nullptr, 10);
}

// FILE's finite points in file order (colours kept when asked), unorganized.
PointCloud finite_points(const char* path, bool colors) {
  const PointCloud file = cloudforge::read_point_cloud(path);
  PointCloud cloud;
  for (std::size_t i = 0; i < file.size(); ++i) {
    if (!file.points[i].allFinite()) continue;
    cloud.points.push_back(file.points[i]);
    if (colors) cloud.colors.push_back(file.colors.at(i));
  }
  cloud.set_unorganized();
  return cloud;
}

bool write_segments(const char* path, const std::vector<std::vector<std::size_t>>& segments) {
  FILE* f = std::fopen(path, "w");
  if (!f) return false;
  for (const auto& list : segments) {
    for (std::size_t k = 0; k < list.size(); ++k) std::fprintf(f, k ? " %zu" : "%zu", list[k]);
    std::fprintf(f, "\n");
  }
  return std::fclose(f) == 0;
}

// float32 nx ny nz curvature per point (the peer's optional input).
bool write_normals(const char* path, const std::vector<Eigen::Vector3f>& normals,
                   const std::vector<float>& curvature) {
  if (std::string(path) == "-") return true;
  FILE* f = std::fopen(path, "wb");
  if (!f) return false;
  for (std::size_t i = 0; i < normals.size(); ++i) {
    const float v[4] = {normals[i].x(), normals[i].y(), normals[i].z(), curvature[i]};
    std::fwrite(v, sizeof v, 1, f);
  }
  return std::fclose(f) == 0;
}

int report(double seconds, const std::vector<std::vector<std::size_t>>& segments, double prep,
           const char* out) {
  if (!write_segments(out, segments)) return 1;
  std::printf("%.6f %zu %.6f\n", seconds, segments.size(), prep);
  return 0;
}

int smooth(int argc, char** argv) {
  PointCloud cloud = finite_points(argv[2], false);
  if (argc > 11) cloudforge::set_thread_limit(size_arg(argv[11]));
  const std::size_t k = size_arg(argv[4]);
  cloudforge::NormalsResult normals;
  const double prep = median_seconds(std::atoi(argv[3]), [&] {
    normals = cloudforge::add_normals(cloud, {.neighborhood = cloudforge::Neighborhood::knn(k)});
  });
  if (argc > 10 && !write_normals(argv[10], cloud.normals, normals.curvature)) return 1;
  const cloudforge::RegionGrowingOptions options{.k = k,
                                                 .smoothness_deg = std::atof(argv[5]),
                                                 .curvature_threshold = std::atof(argv[6]),
                                                 .min_cluster_size = size_arg(argv[7]),
                                                 .max_cluster_size = size_arg(argv[8])};
  cloudforge::Clusters c;
  const double seconds = median_seconds(
      std::atoi(argv[3]), [&] { c = cloudforge::estimate_region_growing(cloud, options); });
  return report(seconds, c.indices, prep, argv[9]);
}

int color(int argc, char** argv) {
  const PointCloud cloud = finite_points(argv[2], true);
  if (argc > 12) cloudforge::set_thread_limit(size_arg(argv[12]));
  const cloudforge::ColorRegionGrowingOptions options{.point_color_threshold = std::atof(argv[4]),
                                                      .region_color_threshold = std::atof(argv[5]),
                                                      .distance_threshold = std::atof(argv[6]),
                                                      .k = size_arg(argv[7]),
                                                      .region_neighbors = size_arg(argv[8]),
                                                      .min_cluster_size = size_arg(argv[9]),
                                                      .max_cluster_size = size_arg(argv[10])};
  cloudforge::Clusters c;
  const double seconds = median_seconds(
      std::atoi(argv[3]), [&] { c = cloudforge::estimate_color_region_growing(cloud, options); });
  return report(seconds, c.indices, 0, argv[11]);
}

int planes(int argc, char** argv) {
  const PointCloud file = cloudforge::read_point_cloud(argv[2]);
  PointCloud cloud;
  cloud.points = file.points;
  cloud.width = file.width;
  cloud.height = file.height;
  cloud.sensor_pose = file.sensor_pose;
  if (argc > 12) cloudforge::set_thread_limit(size_arg(argv[12]));
  const int runs = std::atoi(argv[3]);
  cloudforge::OrganizedPlaneOptions options{.min_inliers = size_arg(argv[4]),
                                            .angular_threshold_deg = std::atof(argv[5]),
                                            .distance_threshold = std::atof(argv[6]),
                                            .max_curvature = std::atof(argv[7])};
  options.normals.smoothing_size = static_cast<float>(std::atof(argv[8]));
  options.normals.max_depth_change_factor = static_cast<float>(std::atof(argv[9]));
  cloudforge::OrganizedPlanesResult r;
  const double seconds =
      median_seconds(runs, [&] { r = cloudforge::segment_organized_planes(cloud, options); });
  std::vector<std::vector<std::size_t>> segments;
  for (const auto& p : r.planes) segments.push_back(p.inliers);
  PointCloud with_normals = cloud;
  const cloudforge::NormalsResult normals =
      cloudforge::add_integral_normals(with_normals, options.normals);
  if (argc > 11 && !write_normals(argv[11], with_normals.normals, normals.curvature)) return 1;
  const double segment_only = median_seconds(
      runs, [&] { r = cloudforge::segment_organized_planes(with_normals, options); });
  return report(seconds, segments, segment_only, argv[10]);
}

}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "";
  if (mode == "smooth" && argc >= 10) return smooth(argc, argv);
  if (mode == "color" && argc >= 12) return color(argc, argv);
  if (mode == "planes" && argc >= 11) return planes(argc, argv);
  std::fprintf(stderr,
               "usage: region_growing_timer smooth FILE RUNS K ANGLE_DEG CURVATURE MIN MAX OUT "
               "[NORMALS] [THREADS]\n"
               "       region_growing_timer color FILE RUNS POINT_COLOR REGION_COLOR DISTANCE K "
               "REGION_K MIN MAX OUT [THREADS]\n"
               "       region_growing_timer planes FILE RUNS MIN_INLIERS ANGLE_DEG DISTANCE "
               "MAX_CURVATURE SMOOTHING DEPTH_CHANGE OUT [NORMALS] [THREADS]\n");
  return 2;
}
