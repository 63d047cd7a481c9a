// Adaptive octree sampling: the complexity measure on shapes with known eigenvalues, and a scene of
// planes plus a sphere that must keep more points per unit area on the sphere.
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/filters/adaptive_octree.hpp"
#include "cloudforge/filters/voxel_grid.hpp"

using namespace cloudforge;

namespace {

std::vector<std::uint32_t> all_of(std::size_t n) {
  std::vector<std::uint32_t> ids(n);
  for (std::size_t i = 0; i < n; ++i) ids[i] = static_cast<std::uint32_t>(i);
  return ids;
}

double complexity(const std::vector<Eigen::Vector3f>& pts) {
  return octree_cell_complexity(pts, all_of(pts.size()));
}

// A floor and two walls (32 m^2, red), a sphere of radius 0.5 m (blue) and optionally a tilted
// planar square (1.96 m^2, green), sampled uniformly by area at `density` points per m^2.
struct Scene {
  PointCloud cloud;
  Eigen::Vector3f centre{0.6f, -0.4f, 0.9f};
  float radius = 0.5f;
  double plane_area = 32;
  double sphere_area = 4 * std::numbers::pi * 0.25;
  double tilted_area = 1.96;
};

Scene make_scene(double density, std::uint32_t seed, bool tilted = false) {
  Scene s;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-2.0f, 2.0f), h(0.0f, 2.0f), t(-0.7f, 0.7f);
  std::normal_distribution<float> g(0.0f, 1.0f);
  auto add = [&](const Eigen::Vector3f& p, Rgb8 colour) {
    s.cloud.points.push_back(p);
    s.cloud.colors.push_back(colour);
  };
  auto count = [&](double area) { return static_cast<int>(area * density); };
  const Rgb8 red{255, 0, 0}, green{0, 255, 0}, blue{0, 0, 255};
  for (int i = 0; i < count(16); ++i) add({u(rng), u(rng), 0}, red);
  for (int i = 0; i < count(8); ++i) add({-2, u(rng), h(rng)}, red);
  for (int i = 0; i < count(8); ++i) add({u(rng), 2, h(rng)}, red);
  for (int i = 0; i < count(s.sphere_area); ++i) {
    add(s.centre + s.radius * Eigen::Vector3f(g(rng), g(rng), g(rng)).normalized(), blue);
  }
  if (tilted) {
    // Normal (1, 1, 1): no cell of the axis-aligned octree meets it in a square.
    const Eigen::Vector3f n = Eigen::Vector3f(1, 1, 1).normalized(), a = n.unitOrthogonal(),
                          b = n.cross(a);
    for (int i = 0; i < count(s.tilted_area); ++i) {
      add(Eigen::Vector3f(-0.8f, 1.0f, 0.9f) + t(rng) * a + t(rng) * b, green);
    }
  }
  s.cloud.set_unorganized();
  return s;
}

// Representatives per m^2 of each surface: a leaf's averaged colour says which fraction of its
// points came from which surface.
struct Densities {
  double planes = 0, sphere = 0, tilted = 0;
};

Densities densities(const Scene& s, const PointCloud& out) {
  double planes = 0, sphere = 0, tilted = 0;
  for (const Rgb8& c : out.colors) {
    planes += c.r / 255.0;
    tilted += c.g / 255.0;
    sphere += c.b / 255.0;
  }
  return {planes / s.plane_area, sphere / s.sphere_area, tilted / s.tilted_area};
}

}  // namespace

TEST(AdaptiveOctree, ComplexityOfShapesWithKnownEigenvalues) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::normal_distribution<float> g(0.0f, 1.0f);
  std::vector<Eigen::Vector3f> square, rect, line, blob, hemisphere, cap;
  for (int i = 0; i < 200000; ++i) {
    square.emplace_back(u(rng), u(rng), 0.0f);
    rect.emplace_back(2 * u(rng), u(rng), 0.0f);  // 2:1 rectangle: lambda3 / lambda2 = 4
    line.emplace_back(u(rng), 0.0f, 0.0f);
    blob.emplace_back(g(rng), g(rng), g(rng));
    Eigen::Vector3f d = Eigen::Vector3f(g(rng), g(rng), g(rng)).normalized();
    d.z() = std::fabs(d.z());
    hemisphere.push_back(d);
    // A cap of half-angle 0.3 rad: z = cos(theta) uniform in [cos 0.3, 1] for area-uniform points.
    const float z = 1.0f - (1.0f - std::cos(0.3f)) * (u(rng) + 1) / 2;
    const float phi = std::numbers::pi_v<float> * u(rng), rho = std::sqrt(1 - z * z);
    cap.emplace_back(rho * std::cos(phi), rho * std::sin(phi), z);
  }
  EXPECT_NEAR(complexity(square), 1.0, 0.02);  // planar: the minimum
  EXPECT_NEAR(complexity(rect), 4.0, 0.1);     // planar but elongated: counts as complex
  EXPECT_NEAR(complexity(hemisphere), 4.0 / 3.0, 0.02);
  EXPECT_NEAR(complexity(cap), 1.0 + 0.09 / 12, 0.006);  // 1 + theta^2 / 12 for a small cap
  EXPECT_GT(complexity(blob), 20.0);                     // isotropic: lambda2 ~ lambda1
  EXPECT_TRUE(std::isinf(complexity(line)));             // lambda1 = lambda2 = 0: the guard
  EXPECT_EQ(complexity(std::vector<Eigen::Vector3f>(10, Eigen::Vector3f(1, 2, 3))), 0.0);
  // Surface variation: 0 on any plane, ~theta^2 / 24 on a cap, 1/3 for an isotropic blob.
  auto variation = [](const std::vector<Eigen::Vector3f>& pts) {
    return octree_cell_surface_variation(pts, all_of(pts.size()));
  };
  EXPECT_NEAR(variation(rect), 0.0, 1e-12);
  EXPECT_NEAR(variation(cap), 0.09 / 24, 0.0005);
  EXPECT_NEAR(variation(blob), 1.0 / 3.0, 0.01);
}

TEST(AdaptiveOctree, KeepsMorePointsPerAreaOnTheSphereThanOnThePlanes) {
  const Scene s = make_scene(4000, 2);
  const PointCloud out = adaptive_octree_sample(s.cloud, {.min_cell_size = 0.02f});
  ASSERT_EQ(out.colors.size(), out.size());
  const Densities d = densities(s, out);
  const double ratio = static_cast<double>(out.size()) / static_cast<double>(s.cloud.size());
  std::printf(
      "[ adaptive ] tau 1.1: %zu -> %zu points (reduction %.4f); per m^2: sphere %.1f, "
      "planes %.1f (%.2fx)\n",
      s.cloud.size(), out.size(), ratio, d.sphere, d.planes, d.sphere / d.planes);
  EXPECT_GT(d.sphere, 2 * d.planes);
  EXPECT_LT(ratio, 0.06);
  // A uniform voxel grid keeps about the same density everywhere: the contrast is adaptive.
  const Densities uniform = densities(s, voxel_downsample(s.cloud, {.voxel_size = 0.1f}));
  EXPECT_LT(uniform.sphere, 1.5 * uniform.planes);
}

TEST(AdaptiveOctree, ComplexityRefinesObliquePlanesLikeCurvature) {
  // The finding documented in adaptive_octree.hpp: lambda3 / (lambda2 - lambda1) refines a flat
  // but tilted square about as much as the sphere; the surface variation refines the sphere only.
  const Scene s = make_scene(4000, 5, true);
  const Densities seed = densities(s, adaptive_octree_sample(s.cloud, {.min_cell_size = 0.02f}));
  const Densities sv = densities(
      s, adaptive_octree_sample(s.cloud, {.criterion = AdaptiveCriterion::SurfaceVariation,
                                          .tau = 0.001,
                                          .min_cell_size = 0.02f}));
  std::printf(
      "[ adaptive ] per m^2, complexity: sphere %.1f tilted plane %.1f planes %.1f; "
      "surface variation: sphere %.1f tilted plane %.1f planes %.1f\n",
      seed.sphere, seed.tilted, seed.planes, sv.sphere, sv.tilted, sv.planes);
  EXPECT_GT(seed.tilted, 0.5 * seed.sphere);
  EXPECT_LT(sv.tilted, 0.2 * sv.sphere);
  EXPECT_GT(sv.sphere, 5 * sv.planes);
}

TEST(AdaptiveOctree, CoarseCellsOfSeveralPlanesCanStopAtTheRoot) {
  // The whole scene (floor, two walls, small sphere) scores about 1.3: with tau 1.5 the root is a
  // leaf. max_cell_size forces the first splits.
  const Scene s = make_scene(1000, 6);
  EXPECT_EQ(adaptive_octree_sample(s.cloud, {.tau = 1.5}).size(), 1u);
  EXPECT_GT(adaptive_octree_sample(s.cloud, {.tau = 1.5, .max_cell_size = 0.6f}).size(), 50u);
}

TEST(AdaptiveOctree, AveragesAttributesAndIsDeterministic) {
  const Scene s = make_scene(2000, 3);
  set_thread_limit(1);
  const PointCloud one = adaptive_octree_sample(s.cloud, {.min_cell_size = 0.05f});
  set_thread_limit(0);
  const PointCloud all = adaptive_octree_sample(s.cloud, {.min_cell_size = 0.05f});
  EXPECT_TRUE(one.identical_to(all));
  // Cells on one surface keep its colour exactly; the floor (z = 0) keeps z = 0.
  std::size_t floor_cells = 0;
  for (std::size_t i = 0; i < all.size(); ++i) {
    const Eigen::Vector3f& p = all.points[i];
    if (all.colors[i] == Rgb8{255, 0, 0} && p.x() > -1.9f && p.y() < 1.9f) {
      ++floor_cells;
      EXPECT_NEAR(p.z(), 0.0f, 1e-6f);
    }
  }
  EXPECT_GT(floor_cells, 0u);
  // min_cell_size bounds the refinement: leaves are at least min_cell_size / 2 across.
  const PointCloud fine =
      adaptive_octree_sample(s.cloud, {.tau = 1.01, .min_cell_size = 0.2f, .min_points = 2});
  EXPECT_LE(fine.size(), voxel_downsample(s.cloud, {.voxel_size = 0.1f}).size());
}

TEST(AdaptiveOctree, RejectsBadOptions) {
  const Scene s = make_scene(10, 4);
  for (const double tau : {1.0, 0.5, std::nan(""), static_cast<double>(INFINITY)}) {
    try {
      adaptive_octree_sample(s.cloud, {.tau = tau});
      ADD_FAILURE() << "no throw for tau " << tau;
    } catch (const InvalidArgument& e) {
      EXPECT_EQ(e.option(), "tau");
    }
  }
  for (const double tau : {0.0, 0.34, 1.1}) {
    const AdaptiveOctreeOptions o{.criterion = AdaptiveCriterion::SurfaceVariation, .tau = tau};
    EXPECT_THROW(adaptive_octree_sample(s.cloud, o), InvalidArgument) << tau;
  }
  EXPECT_THROW(adaptive_octree_sample(s.cloud, {.min_cell_size = 0}), InvalidArgument);
  EXPECT_THROW(adaptive_octree_sample(s.cloud, {.max_cell_size = -1}), InvalidArgument);
  EXPECT_TRUE(adaptive_octree_sample(PointCloud{}).empty());
}
