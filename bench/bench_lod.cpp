// Google Benchmark of the viewer's LOD tree build on a synthetic terrain-like cloud
// (CLOUDFORGE_BENCH_POINTS points, default 16M) at 1, 2, ... threads (the argument), and of the
// content hash the LOD cache is keyed by (in memory and through a file). Counters: points/s in all
// and per thread.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "cloudforge/core/content_hash.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/viewer/lod_octree.hpp"

namespace {

using namespace cloudforge;

std::size_t bench_points() {
  const char* env = std::getenv("CLOUDFORGE_BENCH_POINTS");
  return env ? std::strtoull(env, nullptr, 10) : 16'000'000;
}

// A rolling 500 m x 500 m ground with 2 cm of noise: the surface-like spread of a lidar scan.
const std::vector<Eigen::Vector3f>& terrain() {
  static const std::vector<Eigen::Vector3f> points = [] {
    std::vector<Eigen::Vector3f> p(bench_points());
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(0.0f, 500.0f);
    std::normal_distribution<float> noise(0.0f, 0.02f);
    for (auto& q : p) {
      const float x = u(rng), y = u(rng);
      q = {x, y, 5.0f * std::sin(x * 0.02f) * std::cos(y * 0.03f) + noise(rng)};
    }
    return p;
  }();
  return points;
}

void BM_BuildLodTree(benchmark::State& state) {
  const auto& points = terrain();
  set_thread_limit(static_cast<std::size_t>(state.range(0)));
  for (auto _ : state) {
    viewer::LodTree tree = viewer::build_lod_tree(points);
    benchmark::DoNotOptimize(tree.nodes.data());
  }
  set_thread_limit(0);
  const double n = static_cast<double>(points.size()) * static_cast<double>(state.iterations());
  state.counters["points/s"] = benchmark::Counter(n, benchmark::Counter::kIsRate);
  state.counters["points/s/thread"] =
      benchmark::Counter(n / static_cast<double>(state.range(0)), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_BuildLodTree)
    ->Arg(1)
    ->Arg(2)
    ->Arg(4)
    ->Arg(8)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MeasureProcessCPUTime();

void BM_ContentHash(benchmark::State& state) {
  const auto& points = terrain();
  const std::span<const std::byte> bytes = std::as_bytes(std::span(points));
  for (auto _ : state) benchmark::DoNotOptimize(content_hash(bytes));
  state.SetBytesProcessed(static_cast<std::int64_t>(bytes.size()) * state.iterations());
}
BENCHMARK(BM_ContentHash)->Unit(benchmark::kMillisecond)->UseRealTime();

// The same bytes from a file (in the page cache after the first run): mmap and page faults too.
void BM_HashFile(benchmark::State& state) {
  const auto& points = terrain();
  const auto file = std::filesystem::temp_directory_path() / "cloudforge-bench-lod-hash.bin";
  std::ofstream(file, std::ios::binary)
      .write(reinterpret_cast<const char*>(points.data()),
             static_cast<std::streamsize>(points.size() * sizeof(points[0])));
  for (auto _ : state) benchmark::DoNotOptimize(hash_file_content(file));
  state.SetBytesProcessed(static_cast<std::int64_t>(points.size() * sizeof(points[0])) *
                          state.iterations());
  std::filesystem::remove(file);
}
BENCHMARK(BM_HashFile)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
