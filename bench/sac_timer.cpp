// cloudforge's side of bench/compare_segmentation.sh: estimate_sample_consensus (plane) on FILE's
// points (x y z only, as the peers' clouds; NaN points kept, skipped by the call) and prints
// "MEDIAN_SECONDS INLIERS NX NY NZ D ITERATIONS" over RUNS runs:
//   sac_timer FILE RUNS THRESHOLD MAX_ITERATIONS [THREADS] [METHOD]
// THREADS: the thread limit (0 = all cores, the default); METHOD: ransac (default), msac,
// mlesac, lo_ransac. Confidence 0.99, as PCL's default probability; seed 1.
#include <cstdio>
#include <cstdlib>
#include <string>

#include "cloudforge/core/parallel.hpp"
#include "cloudforge/io/io.hpp"
#include "cloudforge/segmentation/sample_consensus.hpp"
#include "median_time.hpp"

int main(int argc, char** argv) {
  if (argc < 5) {
    std::fprintf(stderr,
                 "usage: sac_timer FILE RUNS THRESHOLD MAX_ITERATIONS [THREADS] [METHOD]\n");
    return 2;
  }
  const cloudforge::PointCloud file = cloudforge::read_point_cloud(argv[1]);
  cloudforge::PointCloud cloud;
  cloud.points = file.points;
  cloud.width = file.width;
  cloud.height = file.height;
  if (argc > 5) cloudforge::set_thread_limit(std::strtoull(argv[5], nullptr, 10));
  cloudforge::SacOptions options{.distance_threshold = std::atof(argv[3]),
                                 .max_iterations = std::strtoull(argv[4], nullptr, 10),
                                 .confidence = 0.99};
  if (argc > 6) {
    const auto method = cloudforge::value_named<cloudforge::SacMethod>(cloudforge::kSacMethodNames,
                                                                       std::string(argv[6]));
    if (!method) return 2;
    options.method = *method;
  }
  cloudforge::SacResult r;
  const double seconds = median_seconds(
      std::atoi(argv[2]), [&] { r = cloudforge::estimate_sample_consensus(cloud, options); });
  if (r.coefficients.size() != 4) return 1;
  std::printf("%.6f %zu %.9f %.9f %.9f %.9f %zu\n", seconds, r.inlier_count, r.coefficients[0],
              r.coefficients[1], r.coefficients[2], r.coefficients[3], r.iterations);
  return 0;
}
