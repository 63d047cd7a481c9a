// Rasterization and texture projection on the Stanford bunny ($CLOUDFORGE_DATA/meshes/
// stanford-bunny.obj, else a 80k-triangle UV sphere): a 640 x 480 z-buffer, an RGB-D render,
// per-vertex colours and a texture atlas from four rendered views.
//   bench_texture [Google Benchmark flags]
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include <benchmark/benchmark.h>

#include "cloudforge/io/obj/obj.hpp"
#include "cloudforge/rgbd/rasterize.hpp"
#include "cloudforge/rgbd/texture_atlas.hpp"
#include "cloudforge/rgbd/texture_projection.hpp"

using namespace cloudforge;

namespace {

TriangleMesh uv_sphere(int rings, int segments) {
  TriangleMesh m;
  for (int r = 0; r <= rings; ++r) {
    const double theta = M_PI * r / rings;
    for (int s = 0; s < segments; ++s) {
      const double phi = 2 * M_PI * s / segments;
      m.vertices.emplace_back(static_cast<float>(std::sin(theta) * std::cos(phi)),
                              static_cast<float>(std::sin(theta) * std::sin(phi)),
                              static_cast<float>(std::cos(theta)));
    }
  }
  for (int r = 0; r < rings; ++r) {
    for (int s = 0; s < segments; ++s) {
      const auto a = static_cast<std::uint32_t>(r * segments + s);
      const auto b = static_cast<std::uint32_t>(r * segments + (s + 1) % segments);
      const auto c = a + static_cast<std::uint32_t>(segments),
                 d = b + static_cast<std::uint32_t>(segments);
      m.triangles.push_back({a, c, b});
      m.triangles.push_back({b, c, d});
    }
  }
  return m;
}

// The mesh scaled into the unit ball about the origin.
const TriangleMesh& scene() {
  static const TriangleMesh mesh = [] {
    const char* root = std::getenv("CLOUDFORGE_DATA");
    TriangleMesh m;
    const auto path = std::filesystem::path(root ? root : "") / "meshes" / "stanford-bunny.obj";
    if (root != nullptr && std::filesystem::exists(path)) {
      m = read_obj(path.string());
    } else {
      m = uv_sphere(200, 200);
    }
    Eigen::Vector3f lo = m.vertices[0], hi = m.vertices[0];
    for (const auto& p : m.vertices) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    const Eigen::Vector3f centre = (lo + hi) / 2;
    const float radius = (hi - lo).norm() / 2;
    for (auto& p : m.vertices) p = (p - centre) / radius;
    m.vertex_colors.resize(m.vertices.size());
    for (std::size_t i = 0; i < m.vertices.size(); ++i) {
      const Eigen::Vector3f c = 127.5f * (m.vertices[i].array() + 1.0f).matrix();
      m.vertex_colors[i] = {static_cast<std::uint8_t>(c.x()), static_cast<std::uint8_t>(c.y()),
                            static_cast<std::uint8_t>(c.z())};
    }
    return m;
  }();
  return mesh;
}

Camera camera_at(const Eigen::Vector3d& eye) {
  PinholeIntrinsics k;
  k.width = 640, k.height = 480, k.fx = k.fy = 525, k.cx = 319.5, k.cy = 239.5;
  const Eigen::Vector3d z = -eye.normalized();
  const Eigen::Vector3d x = (-Eigen::Vector3d::UnitY()).cross(z).normalized();
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() << x, z.cross(x), z;
  pose.translation() = eye;
  return {k, pose};
}

struct Views {
  std::vector<Camera> cameras;
  std::vector<Image> images;
};

const Views& views() {
  static const Views v = [] {
    Views out;
    for (const Eigen::Vector3d& eye :
         {Eigen::Vector3d(0, 0, 3), Eigen::Vector3d(3, 0.3, 0), Eigen::Vector3d(0, 0.5, -3),
          Eigen::Vector3d(-3, 0.2, 0.5)}) {
      out.cameras.push_back(camera_at(eye));
      out.images.push_back(render_rgbd(scene(), out.cameras.back()).colour);
    }
    return out;
  }();
  return v;
}

void BM_RasterizeMesh(benchmark::State& state) {
  const Camera c = camera_at({0, 0, 3});
  for (auto _ : state) {
    benchmark::DoNotOptimize(rasterize_mesh(scene(), c.intrinsics, c.camera_to_world));
  }
  state.counters["triangles"] = static_cast<double>(scene().triangles.size());
}
BENCHMARK(BM_RasterizeMesh)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_RenderRgbd(benchmark::State& state) {
  const Camera c = camera_at({0, 0, 3});
  for (auto _ : state) benchmark::DoNotOptimize(render_rgbd(scene(), c));
}
BENCHMARK(BM_RenderRgbd)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_VertexColorsFourViews(benchmark::State& state) {
  const Views& v = views();
  const auto mode = state.range(0) == 0 ? ViewSelection::Best : ViewSelection::Blend;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        estimate_vertex_colors(scene(), v.images, v.cameras, {.selection = mode}));
  }
}
BENCHMARK(BM_VertexColorsFourViews)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_TextureAtlasFourViews(benchmark::State& state) {
  const Views& v = views();
  std::size_t charts = 0;
  for (auto _ : state) {
    const TextureAtlasResult r = estimate_texture_atlas(scene(), v.images, v.cameras);
    charts = r.chart_count;
    benchmark::DoNotOptimize(r.atlas.data.data());
  }
  state.counters["charts"] = static_cast<double>(charts);
}
BENCHMARK(BM_TextureAtlasFourViews)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
