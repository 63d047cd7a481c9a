// Google Benchmark of outlier removal and the organized depth filters on the synthetic range
// scanner's scene: one merged unorganized cloud of CLOUDFORGE_BENCH_POINTS points (default 1M)
// for statistical / radius outlier removal, and one 640 x 480 organized scan with holes for the
// depth filters. Side-by-side numbers against PCL and Open3D: bench/compare_filters.sh.
#include <cstdlib>
#include <limits>
#include <vector>

#include <benchmark/benchmark.h>

#include "cloudforge/filters/organized_depth.hpp"
#include "cloudforge/filters/outliers.hpp"
#include "cloudforge/synth/range_scanner.hpp"

namespace {

using namespace cloudforge;

std::size_t bench_points() {
  const char* env = std::getenv("CLOUDFORGE_BENCH_POINTS");
  return env ? std::strtoull(env, nullptr, 10) : 1'000'000;
}

const PointCloud& merged_scans() {
  static const PointCloud cloud = [] {
    PointCloud c;
    const auto poses = sample_scene_viewpoints(4);
    for (std::size_t s = 0; s < poses.size() && c.size() < bench_points(); ++s) {
      const PointCloud scan = scan_sample_scene(
          {.width = 800, .height = 600, .seed = s + 1, .sensor_to_world = poses[s]});
      for (const auto& p : scan.points) {
        if (is_finite(p) && c.size() < bench_points()) c.points.push_back(p);
      }
    }
    c.set_unorganized();
    return c;
  }();
  return cloud;
}

// A VGA scan in the sensor frame (as depth cameras deliver it) with every 97th pixel dropped and
// a few larger holes.
const PointCloud& depth_scan() {
  static const PointCloud cloud = [] {
    const auto pose = sample_scene_viewpoints(1).front();
    PointCloud c = scan_sample_scene({.width = 640, .height = 480, .sensor_to_world = pose});
    const Eigen::Isometry3f to_sensor = pose.cast<float>().inverse();
    for (auto& p : c.points) p = to_sensor * p;
    c.sensor_pose = Eigen::Isometry3f::Identity();
    const Eigen::Vector3f nan = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
    for (std::size_t i = 0; i < c.size(); i += 97) c.points[i] = nan;
    for (std::size_t r = 200; r < 206; ++r) {
      for (std::size_t col = 300; col < 310; ++col) c.points[r * 640 + col] = nan;
    }
    return c;
  }();
  return cloud;
}

void set_items(benchmark::State& state, std::size_t n) {
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(n));
}

void BM_StatisticalOutlierRemoval(benchmark::State& state) {
  const PointCloud& cloud = merged_scans();
  const StatisticalOutlierOptions opt{.k = static_cast<std::size_t>(state.range(0))};
  for (auto _ : state) benchmark::DoNotOptimize(statistical_outlier_removal_indices(cloud, opt));
  set_items(state, cloud.size());
}
BENCHMARK(BM_StatisticalOutlierRemoval)->Arg(10)->Arg(50)->Unit(benchmark::kMillisecond);

void BM_RadiusOutlierRemoval(benchmark::State& state) {
  const PointCloud& cloud = merged_scans();
  const RadiusOutlierOptions opt{.radius = 0.01,
                                 .min_neighbors = static_cast<std::size_t>(state.range(0))};
  for (auto _ : state) benchmark::DoNotOptimize(radius_outlier_removal_indices(cloud, opt));
  set_items(state, cloud.size());
}
BENCHMARK(BM_RadiusOutlierRemoval)->Arg(5)->Arg(20)->Unit(benchmark::kMillisecond);

void BM_MedianFilterDepth(benchmark::State& state) {
  const PointCloud& scan = depth_scan();
  const MedianDepthOptions opt{.window = static_cast<std::size_t>(state.range(0)),
                               .max_depth_change = 0.05};
  for (auto _ : state) benchmark::DoNotOptimize(median_filter_depth(scan, opt));
  set_items(state, scan.size());
}
BENCHMARK(BM_MedianFilterDepth)->Arg(3)->Arg(5)->Arg(7)->Unit(benchmark::kMillisecond);

void BM_BilateralFilterDepth(benchmark::State& state) {
  const PointCloud& scan = depth_scan();
  const BilateralDepthOptions opt{.sigma_spatial = double(state.range(0)), .sigma_depth = 0.02};
  for (auto _ : state) benchmark::DoNotOptimize(bilateral_filter_depth(scan, opt));
  set_items(state, scan.size());
}
BENCHMARK(BM_BilateralFilterDepth)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

void BM_FillDepthHoles(benchmark::State& state) {
  const PointCloud& scan = depth_scan();
  FillDepthHolesOptions opt;
  if (state.range(0) == 1) opt.intrinsics = estimate_pinhole_intrinsics(scan);
  for (auto _ : state) benchmark::DoNotOptimize(fill_depth_holes(scan, opt));
  set_items(state, scan.size());
}
// 0: intrinsics estimated on every call; 1: given.
BENCHMARK(BM_FillDepthHoles)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
