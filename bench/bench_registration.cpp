// Global registration: Google Benchmark cases on PCL's bunny scans (bun0.pcd -> bun4.pcd, read
// from $CLOUDFORGE_DATA/clouds): the one call (downsampling, normals, FPFH, search) and the
// searches alone on prepared clouds, for RANSAC with pre-rejection and FGR.
#include <cstdlib>
#include <optional>
#include <string>

#include <benchmark/benchmark.h>

#include "cloudforge/features/fpfh.hpp"
#include "cloudforge/features/normals.hpp"
#include "cloudforge/filters/voxel_grid.hpp"
#include "cloudforge/io/pcd/pcd.hpp"
#include "cloudforge/registration/global.hpp"

using namespace cloudforge;

namespace {

std::optional<PointCloud> bunny(const std::string& name) {
  const char* root = std::getenv("CLOUDFORGE_DATA");
  if (root == nullptr) return std::nullopt;
  return read_pcd(std::string(root) + "/clouds/" + name);
}

// The clouds register_global would search: 6 mm voxels (the bbox diagonal / 40), normals and FPFH
// at 2 and 5 voxels.
struct Prepared {
  PointCloud cloud;
  FeatureHistograms features;
};

Prepared prepare(const PointCloud& c) {
  constexpr float kVoxel = 0.006f;
  Prepared p{voxel_downsample(c, {.voxel_size = kVoxel}), {}};
  NormalOptions n;
  n.neighborhood = Neighborhood::hybrid(30, 2 * kVoxel);
  add_normals(p.cloud, n);
  p.features = estimate_fpfh(p.cloud, {.neighborhood = Neighborhood::hybrid(100, 5 * kVoxel)});
  return p;
}

void BM_RegisterGlobal(benchmark::State& state, GlobalMethod method) {
  const auto source = bunny("bun0.pcd"), target = bunny("bun4.pcd");
  if (!source || !target) {
    state.SkipWithError("CLOUDFORGE_DATA not set");
    return;
  }
  GlobalResult r;
  for (auto _ : state) {
    r = register_global(*source, *target, {.method = method});
    benchmark::DoNotOptimize(r);
  }
  state.counters["fitness"] = r.fitness;
  state.counters["valid"] = r.valid ? 1 : 0;
}
BENCHMARK_CAPTURE(BM_RegisterGlobal, ransac, GlobalMethod::Ransac)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_RegisterGlobal, fgr, GlobalMethod::Fgr)->Unit(benchmark::kMillisecond);

void BM_SearchOnly(benchmark::State& state, GlobalMethod method) {
  const auto source = bunny("bun0.pcd"), target = bunny("bun4.pcd");
  if (!source || !target) {
    state.SkipWithError("CLOUDFORGE_DATA not set");
    return;
  }
  const Prepared s = prepare(*source), t = prepare(*target);
  constexpr double kDistance = 0.009;  // 1.5 voxels
  for (auto _ : state) {
    const GlobalResult r =
        method == GlobalMethod::Ransac
            ? estimate_ransac_prerejective(s.cloud, t.cloud, s.features, t.features,
                                           {.max_correspondence_distance = kDistance})
            : estimate_fgr(s.cloud, t.cloud, s.features, t.features,
                           {.max_correspondence_distance = kDistance});
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK_CAPTURE(BM_SearchOnly, ransac, GlobalMethod::Ransac)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SearchOnly, fgr, GlobalMethod::Fgr)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
