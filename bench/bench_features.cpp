// Normals and features: Google Benchmark cases, plus the modes bench/compare_features.sh drives
// (same inputs for cloudforge, PCL and Open3D; accuracy against known normals).
//   bench_features                                   Google Benchmark cases (synthetic inputs)
//   bench_features make DIR [TABLE.pcd] [FANDISK.obj] the shared inputs (PCD, truth in normals)
//   bench_features normals FILE K RUNS OUT.f32 [REFINE]  median s of kNN normals (REFINE robust
//                                                    re-fits, default 0); normals as float32
//   bench_features integral FILE RUNS OUT.f32 [MIN]  median s of integral-image normals
//   (covariance;
//                                                    MIN: min_smoothing_size, default 1)
//   bench_features fpfh FILE RADIUS RUNS             median s of FPFH (the file's normals)
//   bench_features mst N K [SIGMA]                   s and peak RSS of normals + MST orientation
//   bench_features error TRUTH.pcd EST.f32           mean and p95 unoriented angular error (deg)
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "cloudforge/features/fpfh.hpp"
#include "cloudforge/features/integral_normals.hpp"
#include "cloudforge/features/normals.hpp"
#include "cloudforge/io/obj/obj.hpp"
#include "cloudforge/io/pcd/pcd.hpp"
#include "median_time.hpp"

using namespace cloudforge;

namespace {

PointCloud noisy_sphere(std::size_t n, float sigma, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0, 1);
  PointCloud c;
  c.points.reserve(n);
  c.normals.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::Vector3f d(g(rng), g(rng), g(rng));
    d.normalize();
    c.points.push_back(d * (1.0f + sigma * g(rng)));
    c.normals.push_back(d);
  }
  c.set_unorganized();
  return c;
}

// Area-uniform samples of a mesh, truth = the face normal.
PointCloud sample_mesh(const TriangleMesh& m, std::size_t n, std::uint32_t seed) {
  std::vector<double> cum;
  double total = 0;
  for (const auto& t : m.triangles) {
    const Eigen::Vector3f a = m.vertices[t[0]], b = m.vertices[t[1]], c = m.vertices[t[2]];
    total += 0.5 * static_cast<double>((b - a).cross(c - a).norm());
    cum.push_back(total);
  }
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  PointCloud c;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t f = static_cast<std::size_t>(
        std::lower_bound(cum.begin(), cum.end(), u(rng) * total) - cum.begin());
    const auto& t = m.triangles[std::min(f, m.triangles.size() - 1)];
    const Eigen::Vector3f a = m.vertices[t[0]], b = m.vertices[t[1]], cc = m.vertices[t[2]];
    double s = u(rng), r = u(rng);
    if (s + r > 1) {
      s = 1 - s;
      r = 1 - r;
    }
    c.points.push_back(a + static_cast<float>(s) * (b - a) + static_cast<float>(r) * (cc - a));
    c.normals.push_back((b - a).cross(cc - a).normalized());
  }
  c.set_unorganized();
  return c;
}

// A 640 x 480 depth image (camera frame): a floor, a back wall, a tilted box face and a cylinder,
// with depth noise sigma 0.0015 z^2 (a structured-light sensor's), truth normals facing the camera.
PointCloud depth_scene(std::uint32_t seed) {
  const int w = 640, h = 480;
  const float f = 525, cx = 319.5f, cy = 239.5f;
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0, 1);
  PointCloud c;
  c.width = w;
  c.height = h;
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const Eigen::Vector3f ray((static_cast<float>(u) - cx) / f, (static_cast<float>(v) - cy) / f,
                                1);
      float best = 1e9f;
      Eigen::Vector3f n(0, 0, -1);
      auto plane = [&](const Eigen::Vector3f& pn, float d) {  // pn . X = d
        const float t = d / pn.dot(ray);
        if (t > 0 && t < best) {
          best = t;
          n = pn;
        }
      };
      plane(Eigen::Vector3f(0, 0, -1), -3.0f);  // wall at z = 3
      plane(Eigen::Vector3f(0, -1, 0), -0.8f);  // floor at y = 0.8 (y down)
      {
        const Eigen::Vector3f pn = Eigen::Vector3f(0.5f, -0.2f, -1).normalized();
        const float t = (pn.dot(Eigen::Vector3f(-0.6f, 0.2f, 2.0f))) / pn.dot(ray);
        const Eigen::Vector3f x = ray * t;
        if (t > 0 && t < best && x.x() > -1.0f && x.x() < -0.3f && x.y() > -0.2f && x.y() < 0.6f) {
          best = t;
          n = pn;
        }
      }
      {  // cylinder along y, centre (0.5, *, 2.2), radius 0.35, y in [-0.5, 0.8]
        const float a = ray.x() * ray.x() + ray.z() * ray.z();
        const float b = -2 * (0.5f * ray.x() + 2.2f * ray.z());
        const float cc = 0.25f + 2.2f * 2.2f - 0.35f * 0.35f;
        const float disc = b * b - 4 * a * cc;
        if (disc >= 0) {
          const float t = (-b - std::sqrt(disc)) / (2 * a);
          const Eigen::Vector3f x = ray * t;
          if (t > 0 && t < best && x.y() > -0.5f && x.y() < 0.8f) {
            best = t;
            n = Eigen::Vector3f(x.x() - 0.5f, 0, x.z() - 2.2f).normalized();
          }
        }
      }
      const float z = best + 0.0015f * best * best * g(rng);
      c.points.push_back(ray * z);
      c.normals.push_back(n);
    }
  }
  return c;
}

double peak_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

void write_f32(const std::string& path, const std::vector<Eigen::Vector3f>& normals) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(normals.data()),
            static_cast<std::streamsize>(normals.size() * sizeof(Eigen::Vector3f)));
}

int run_mode(int argc, char** argv) {
  const std::string mode = argv[1];
  if (mode == "make" && argc >= 3) {
    const std::string dir = argv[2];
    write_pcd(dir + "/sphere_0.002.pcd", noisy_sphere(100000, 0.002f, 1));
    write_pcd(dir + "/sphere_0.01.pcd", noisy_sphere(100000, 0.01f, 2));
    write_pcd(dir + "/sphere_1m.pcd", noisy_sphere(1000000, 0.002f, 3));
    write_pcd(dir + "/depth_scene.pcd", depth_scene(4));
    if (argc >= 4) {
      const PointCloud t = read_pcd(argv[3]);
      std::vector<std::size_t> keep;
      for (std::size_t i = 0; i < t.size(); ++i) {
        if (is_finite(t.points[i])) keep.push_back(i);
      }
      PointCloud finite;
      for (std::size_t i : keep) finite.points.push_back(t.points[i]);
      finite.set_unorganized();
      add_normals(finite, {.neighborhood = Neighborhood::knn(30)});
      finite.extra.clear();
      write_pcd(dir + "/table_finite.pcd", finite);
    }
    if (argc >= 5)
      write_pcd(dir + "/fandisk_samples.pcd", sample_mesh(read_obj(argv[4]), 100000, 5));
    return 0;
  }
  if (mode == "normals" && (argc == 6 || argc == 7)) {
    PointCloud c = read_pcd(argv[2]);
    c.normals.clear();
    const std::size_t k = std::strtoul(argv[3], nullptr, 10);
    const std::size_t refine = argc == 7 ? std::strtoul(argv[6], nullptr, 10) : 0;
    NormalsResult r;
    const double s = median_seconds(std::atoi(argv[4]), [&] {
      r = estimate_normals(c, {.neighborhood = Neighborhood::knn(k), .refine_iterations = refine});
    });
    std::printf("%.6f\n", s);
    write_f32(argv[5], r.normals);
    return 0;
  }
  if (mode == "integral" && (argc == 5 || argc == 6)) {
    PointCloud c = read_pcd(argv[2]);
    c.normals.clear();
    NormalsResult r;
    const double s = median_seconds(std::atoi(argv[3]), [&] {
      r = estimate_integral_normals(
          c, {.smoothing_size = 5,  // PCL NormalSmoothingSize 10 (a full width)
              .min_smoothing_size = argc == 6 ? std::strtof(argv[5], nullptr) : 1.0f,
              .max_depth_change_factor = 0.02f});
    });
    std::printf("%.6f\n", s);
    write_f32(argv[4], r.normals);
    return 0;
  }
  if (mode == "fpfh" && argc == 5) {
    const PointCloud c = read_pcd(argv[2]);
    const float radius = std::strtof(argv[3], nullptr);
    const double s = median_seconds(std::atoi(argv[4]), [&] {
      benchmark::DoNotOptimize(estimate_fpfh(c, {.neighborhood = Neighborhood::within(radius)}));
    });
    std::printf("%.6f\n", s);
    return 0;
  }
  if (mode == "mst" && (argc == 4 || argc == 5)) {
    const std::size_t n = std::strtoul(argv[2], nullptr, 10),
                      k = std::strtoul(argv[3], nullptr, 10);
    PointCloud c = noisy_sphere(n, argc == 5 ? std::strtof(argv[4], nullptr) : 0.002f, 9);
    c.normals.clear();
    const double before = peak_rss_mb();
    const auto t0 = std::chrono::steady_clock::now();
    NormalsResult r = estimate_normals(
        c, {.neighborhood = Neighborhood::knn(k), .orient = NormalOrientation::None});
    const double after_normals = peak_rss_mb();
    const auto t1 = std::chrono::steady_clock::now();
    orient_normals_mst(c.points, r.normals, 10);
    const auto t2 = std::chrono::steady_clock::now();
    std::size_t inward = 0;
    for (std::size_t i = 0; i < n; ++i) inward += r.normals[i].dot(c.points[i]) < 0 ? 1 : 0;
    std::printf(
        "points %zu normals %.2fs mst %.2fs peak_rss_mb before %.0f after_normals %.0f after_mst "
        "%.0f inward %zu\n",
        n, std::chrono::duration<double>(t1 - t0).count(),
        std::chrono::duration<double>(t2 - t1).count(), before, after_normals, peak_rss_mb(),
        inward);
    return 0;
  }
  if (mode == "error" && argc == 4) {
    const PointCloud t = read_pcd(argv[2]);
    std::ifstream in(argv[3], std::ios::binary);
    std::vector<Eigen::Vector3f> est(t.size());
    in.read(reinterpret_cast<char*>(est.data()),
            static_cast<std::streamsize>(est.size() * sizeof(Eigen::Vector3f)));
    if (!in) {
      std::fprintf(stderr, "%s: expected %zu normals\n", argv[3], t.size());
      return 1;
    }
    std::vector<double> err;
    std::size_t nan = 0;
    for (std::size_t i = 0; i < t.size(); ++i) {
      if (!is_finite(t.points[i]) || !t.normals[i].allFinite()) continue;
      if (!est[i].allFinite() || est[i].norm() < 0.5f) {
        ++nan;
        continue;
      }
      const double c = std::abs(static_cast<double>(est[i].normalized().dot(t.normals[i])));
      err.push_back(std::acos(std::min(1.0, c)) * 180 / std::numbers::pi);
    }
    std::sort(err.begin(), err.end());
    double mean = 0;
    for (double e : err) mean += e;
    mean /= static_cast<double>(std::max<std::size_t>(1, err.size()));
    std::printf("%.3f %.3f %zu\n", mean, err.empty() ? 0.0 : err[err.size() * 95 / 100], nan);
    return 0;
  }
  std::fprintf(stderr, "bench_features: bad arguments (see the file's header)\n");
  return 2;
}

void BM_NormalsKnn30(benchmark::State& state) {
  const PointCloud c = noisy_sphere(static_cast<std::size_t>(state.range(0)), 0.002f, 1);
  for (auto _ : state)
    benchmark::DoNotOptimize(estimate_normals(c, {.neighborhood = Neighborhood::knn(30)}));
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * state.range(0));
}
BENCHMARK(BM_NormalsKnn30)->Arg(100000)->Arg(1000000)->Unit(benchmark::kMillisecond);

void BM_OrientMst(benchmark::State& state) {
  const PointCloud c = noisy_sphere(static_cast<std::size_t>(state.range(0)), 0.002f, 1);
  const NormalsResult r = estimate_normals(
      c, {.neighborhood = Neighborhood::knn(20), .orient = NormalOrientation::None});
  for (auto _ : state) {
    std::vector<Eigen::Vector3f> n = r.normals;
    orient_normals_mst(c.points, n, 10);
    benchmark::DoNotOptimize(n);
  }
}
BENCHMARK(BM_OrientMst)->Arg(100000)->Unit(benchmark::kMillisecond);

void BM_IntegralNormals(benchmark::State& state) {
  const PointCloud c = depth_scene(4);
  const auto m = static_cast<IntegralNormalMethod>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(estimate_integral_normals(c, {.method = m}));
}
BENCHMARK(BM_IntegralNormals)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);

void BM_Fpfh(benchmark::State& state) {
  PointCloud c = noisy_sphere(50000, 0.002f, 1);
  for (auto _ : state)
    benchmark::DoNotOptimize(estimate_fpfh(c, {.neighborhood = Neighborhood::within(0.05f)}));
}
BENCHMARK(BM_Fpfh)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 2 && argv[1][0] != '-') {
    try {
      return run_mode(argc, argv);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "bench_features: %s\n", e.what());
      return 1;
    }
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
