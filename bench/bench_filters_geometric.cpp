// Google Benchmark of the geometric filters: voxel_downsample on a synthetic cloud
// (CLOUDFORGE_BENCH_POINTS points, default 5M, uniform in [-50, 50)^3, drawn exactly as
// tools/pcl_reference/pcl_voxel_counts.cpp draws them for PCL's time) and on the real table scene
// ($CLOUDFORGE_DATA/clouds/table_scene_mug_stereo_textured.pcd, skipped when absent).
// Run: bench_filters_geometric --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <random>
#include <string>

#include <benchmark/benchmark.h>

#include "cloudforge/filters/sampling.hpp"
#include "cloudforge/filters/voxel_grid.hpp"
#include "cloudforge/io/pcd/pcd.hpp"

namespace {

using namespace cloudforge;

std::size_t bench_points() {
  const char* env = std::getenv("CLOUDFORGE_BENCH_POINTS");
  return env ? std::strtoull(env, nullptr, 10) : 5'000'000;
}

const PointCloud& random_cloud() {
  static const PointCloud cloud = [] {
    PointCloud c;
    c.points.resize(bench_points());
    std::mt19937 rng(1);
    std::uniform_real_distribution<float> u(-50.0f, 50.0f);
    for (auto& p : c.points) {
      const float x = u(rng), y = u(rng), z = u(rng);
      p = {x, y, z};
    }
    c.set_unorganized();
    return c;
  }();
  return cloud;
}

const std::optional<PointCloud>& table_scene() {
  static const std::optional<PointCloud> cloud = []() -> std::optional<PointCloud> {
    const char* root = std::getenv("CLOUDFORGE_DATA");
    if (root == nullptr) return std::nullopt;
    const auto path =
        std::filesystem::path(root) / "clouds" / "table_scene_mug_stereo_textured.pcd";
    if (!std::filesystem::exists(path)) return std::nullopt;
    return read_pcd(path.string());
  }();
  return cloud;
}

// Argument: voxel size in millimetres.
void BM_VoxelDownsampleRandom(benchmark::State& state) {
  const PointCloud& cloud = random_cloud();
  const float size = static_cast<float>(state.range(0)) / 1000.0f;
  std::size_t voxels = 0;
  for (auto _ : state) {
    const PointCloud out = voxel_downsample(cloud, {.voxel_size = size});
    voxels = out.size();
    benchmark::DoNotOptimize(out.points.data());
  }
  state.counters["voxels"] = static_cast<double>(voxels);
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * cloud.size()));
}

void BM_VoxelDownsampleRandomNearest(benchmark::State& state) {
  const PointCloud& cloud = random_cloud();
  const float size = static_cast<float>(state.range(0)) / 1000.0f;
  for (auto _ : state) {
    const auto kept = voxel_downsample_indices(cloud, {.voxel_size = size});
    benchmark::DoNotOptimize(kept.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * cloud.size()));
}

// The table scene with its colours (PCL's comparison runs VoxelGrid<PointXYZRGBA>).
void BM_VoxelDownsampleTableScene(benchmark::State& state) {
  const auto& cloud = table_scene();
  if (!cloud) {
    state.SkipWithError("CLOUDFORGE_DATA not set or table_scene_mug_stereo_textured.pcd missing");
    return;
  }
  const float size = static_cast<float>(state.range(0)) / 1000.0f;
  std::size_t voxels = 0;
  for (auto _ : state) {
    const PointCloud out = voxel_downsample(*cloud, {.voxel_size = size});
    voxels = out.size();
    benchmark::DoNotOptimize(out.points.data());
  }
  state.counters["voxels"] = static_cast<double>(voxels);
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * cloud->size()));
}

void BM_UniformSampleRandom(benchmark::State& state) {
  const PointCloud& cloud = random_cloud();
  const float size = static_cast<float>(state.range(0)) / 1000.0f;
  for (auto _ : state) {
    const auto kept = uniform_sample_indices(cloud, {.voxel_size = size});
    benchmark::DoNotOptimize(kept.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * cloud.size()));
}

BENCHMARK(BM_VoxelDownsampleRandom)
    ->Arg(1000)
    ->Arg(250)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_VoxelDownsampleRandomNearest)->Arg(1000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_UniformSampleRandom)->Arg(1000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_VoxelDownsampleTableScene)
    ->Arg(10)
    ->Arg(5)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
