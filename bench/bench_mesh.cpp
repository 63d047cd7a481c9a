// Mesh ground-truth tools on the Stanford bunny ($CLOUDFORGE_DATA/meshes/stanford-bunny.obj):
// building the triangle BVH, virtual scans (320 x 240) and point-to-mesh distances.
//   bench_mesh [Google Benchmark flags]
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <random>

#include <benchmark/benchmark.h>

#include "cloudforge/io/obj/obj.hpp"
#include "cloudforge/search/triangle_bvh.hpp"
#include "cloudforge/stats/mesh_distance.hpp"
#include "cloudforge/synth/mesh_sampling.hpp"
#include "cloudforge/synth/mesh_scanner.hpp"

using namespace cloudforge;

namespace {

const std::optional<TriangleMesh>& bunny() {
  static const std::optional<TriangleMesh> mesh = []() -> std::optional<TriangleMesh> {
    const char* root = std::getenv("CLOUDFORGE_DATA");
    if (root == nullptr) return std::nullopt;
    const auto path = std::filesystem::path(root) / "meshes" / "stanford-bunny.obj";
    if (!std::filesystem::exists(path)) return std::nullopt;
    return read_obj(path.string());
  }();
  return mesh;
}

// A 320 x 240 view of the bunny (y up) from 2 bounding-sphere radii, 20 degrees above it.
RangeScanOptions bunny_view(const TriangleMesh& mesh) {
  Eigen::AlignedBox3d box;
  for (const auto& v : mesh.vertices) box.extend(v.cast<double>());
  RangeScanOptions o;
  o.noise_sigma = 0.0005;
  o.sensor_to_world = orbit_viewpoints(box, 1, 2.0, 20, 30, Eigen::Vector3d::UnitY())[0];
  return o;
}

void BM_BuildTriangleBvhBunny(benchmark::State& state) {
  if (!bunny()) return state.SkipWithError("CLOUDFORGE_DATA/meshes/stanford-bunny.obj missing");
  for (auto _ : state) {
    const TriangleBvh bvh(*bunny());
    benchmark::DoNotOptimize(bvh.size());
  }
  state.SetItemsProcessed(
      static_cast<std::int64_t>(state.iterations() * bunny()->triangles.size()));
}

// Argument 0: scan_mesh(mesh, options) (tree built each time); 1: with a tree built once.
void BM_ScanMeshBunny(benchmark::State& state) {
  if (!bunny()) return state.SkipWithError("CLOUDFORGE_DATA/meshes/stanford-bunny.obj missing");
  const RangeScanOptions o = bunny_view(*bunny());
  const TriangleBvh bvh(*bunny());
  std::size_t valid = 0;
  for (auto _ : state) {
    const PointCloud scan =
        state.range(0) == 0 ? scan_mesh(*bunny(), o) : scan_mesh(*bunny(), bvh, o);
    valid = count_finite(scan);
    benchmark::DoNotOptimize(scan.points.data());
  }
  state.counters["valid"] = static_cast<double>(valid);
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * o.width * o.height));
}

// Argument: points, sampled on the surface and moved off it by N(0, 1 mm) along the normal.
void BM_PointToMeshDistancesBunny(benchmark::State& state) {
  if (!bunny()) return state.SkipWithError("CLOUDFORGE_DATA/meshes/stanford-bunny.obj missing");
  PointCloud cloud = sample_mesh_surface(*bunny(), static_cast<std::size_t>(state.range(0)), 7);
  std::mt19937 rng(7);
  std::normal_distribution<float> g(0, 0.001f);
  for (std::size_t i = 0; i < cloud.size(); ++i) cloud.points[i] += g(rng) * cloud.normals[i];
  const TriangleBvh bvh(*bunny());
  double mean = 0;
  for (auto _ : state) {
    const std::vector<double> d = point_to_mesh_distances(cloud, bvh);
    mean = summarize_distances(d).mean;
    benchmark::DoNotOptimize(d.data());
  }
  state.counters["mean_mm"] = mean * 1000;
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * cloud.size()));
}

}  // namespace

BENCHMARK(BM_BuildTriangleBvhBunny)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ScanMeshBunny)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_PointToMeshDistancesBunny)->Arg(100000)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
