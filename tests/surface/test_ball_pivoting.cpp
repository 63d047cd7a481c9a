// Ball pivoting against shapes whose surface is known: a sphere closes (every edge shared by two
// triangles, outward, area 4 pi), a plane gives a single sheet, two spheres two patches, the
// bunny lands on its mesh; bad input is one clear error.
#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <utility>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/io/io.hpp"
#include "cloudforge/stats/compare.hpp"
#include "cloudforge/surface/ball_pivoting.hpp"
#include "cloudforge/synth/mesh_sampling.hpp"
#include "support/meshes.hpp"
#include "support/test_support.hpp"

namespace cloudforge {
namespace {

// Uniform points on the unit sphere about `center`, normals radial.
PointCloud sphere_points(std::size_t n, const Eigen::Vector3f& center, std::uint32_t seed) {
  PointCloud c = sample_mesh_surface(test::icosphere(6, 1.0f), n, seed);
  for (std::size_t i = 0; i < c.size(); ++i) {
    c.points[i] = c.points[i].normalized();
    c.normals[i] = c.points[i];
    c.points[i] += center;
  }
  c.extra.clear();
  return c;
}

// Undirected edge -> number of triangles using it.
std::map<std::pair<std::uint32_t, std::uint32_t>, int> edge_use(const TriangleMesh& m) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> use;
  for (const auto& t : m.triangles) {
    for (int e = 0; e < 3; ++e) {
      const std::uint32_t a = t[e], b = t[(e + 1) % 3];
      ++use[{std::min(a, b), std::max(a, b)}];
    }
  }
  return use;
}

double area(const TriangleMesh& m) {
  double sum = 0;
  for (const auto& t : m.triangles) {
    const Eigen::Vector3d a = m.vertices[t[0]].cast<double>();
    sum += 0.5 *
           (m.vertices[t[1]].cast<double>() - a).cross(m.vertices[t[2]].cast<double>() - a).norm();
  }
  return sum;
}

TEST(BallPivoting, ASphereClosesOutwardWithItsArea) {
  const PointCloud cloud = sphere_points(6000, {0, 0, 0}, 1);
  const BallPivotingResult r = ball_pivoting(cloud);
  ASSERT_EQ(r.radii.size(), 3u);
  const auto use = edge_use(r.mesh);
  std::size_t open = 0;
  for (const auto& [e, n] : use) {
    ASSERT_LE(n, 2) << "edge " << e.first << "-" << e.second << " has " << n << " faces";
    open += n == 1;
  }
  std::printf("sphere: %zu triangles, %zu open edges of %zu, %zu unused, area %.4f\n",
              r.mesh.triangles.size(), open, use.size(), r.unused, area(r.mesh));
  EXPECT_LT(static_cast<double>(open), 0.002 * static_cast<double>(use.size()));
  EXPECT_EQ(open, r.boundary);
  EXPECT_LT(r.unused, 6u);
  EXPECT_NEAR(area(r.mesh), 4 * M_PI, 0.02 * 4 * M_PI);
  for (const auto& t : r.mesh.triangles) {
    const Eigen::Vector3f a = r.mesh.vertices[t[0]];
    const Eigen::Vector3f n = (r.mesh.vertices[t[1]] - a).cross(r.mesh.vertices[t[2]] - a);
    ASSERT_GT(n.dot(a), 0) << "an inward triangle";
  }
  // Euler: a closed sphere has V - E + F = 2.
  if (open == 0) {
    const long v = static_cast<long>(cloud.size() - r.unused);
    EXPECT_EQ(v - static_cast<long>(use.size()) + static_cast<long>(r.mesh.triangles.size()), 2);
  }
}

TEST(BallPivoting, AJitteredPlaneIsOneUpwardSheet) {
  PointCloud c;
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> jitter(-0.2f, 0.2f);
  for (int i = 0; i < 60; ++i) {
    for (int k = 0; k < 60; ++k) {
      c.points.emplace_back(static_cast<float>(i) + jitter(rng),
                            static_cast<float>(k) + jitter(rng), 0);
      c.normals.emplace_back(0, 0, 1);
    }
  }
  c.set_unorganized();
  const BallPivotingResult r = ball_pivoting(c, {.radii = {1.0, 2.0}});
  EXPECT_EQ(r.seeds, 1u);
  // Every interior point is in triangles: about two per point.
  EXPECT_GT(r.mesh.triangles.size(), 2 * 58 * 58 - 200);
  EXPECT_NEAR(area(r.mesh), 59.0 * 59.0, 0.03 * 59 * 59);
  for (const auto& t : r.mesh.triangles) {
    const Eigen::Vector3f a = r.mesh.vertices[t[0]];
    ASSERT_GT((r.mesh.vertices[t[1]] - a).cross(r.mesh.vertices[t[2]] - a).z(), 0);
  }
  for (const auto& [e, n] : edge_use(r.mesh)) ASSERT_LE(n, 2);
}

TEST(BallPivoting, TwoSpheresAreTwoPatches) {
  PointCloud a = sphere_points(2000, {0, 0, 0}, 2);
  const PointCloud b = sphere_points(2000, {5, 0, 0}, 3);
  a.points.insert(a.points.end(), b.points.begin(), b.points.end());
  a.normals.insert(a.normals.end(), b.normals.begin(), b.normals.end());
  a.set_unorganized();
  const BallPivotingResult r = ball_pivoting(a);
  EXPECT_GE(r.seeds, 2u);
  bool crosses = false;
  for (const auto& t : r.mesh.triangles) {
    const bool first = t[0] < 2000;
    crosses |= (t[1] < 2000) != first || (t[2] < 2000) != first;
  }
  EXPECT_FALSE(crosses);
  EXPECT_NEAR(area(r.mesh), 8 * M_PI, 0.04 * 8 * M_PI);
}

TEST(BallPivoting, TheBunnyLandsOnItsMesh) {
  CLOUDFORGE_REQUIRE_DATA(bunny, "meshes/stanford-bunny.obj");
  const TriangleMesh truth = read_mesh(bunny);
  const PointCloud cloud = sample_mesh_surface(truth, 20000, 5);
  const BallPivotingResult r = ball_pivoting(cloud);
  const Comparison c = compare_shapes({.mesh = &r.mesh}, {.mesh = &truth}, {.mesh_samples = 50000});
  // The triangles span the samples: within a fraction of the spacing of the true surface, and
  // covering it (recall at 0.5% of the diagonal).
  std::printf("bunny: %zu triangles, %zu open edges, mean %.3g m, recall %.4f, radii %.3g..\n",
              r.mesh.triangles.size(), r.boundary, c.a_to_b.summary.mean, c.recall, r.radii[0]);
  EXPECT_LT(c.a_to_b.summary.mean, 0.1 * r.radii[0]);
  EXPECT_GT(c.recall, 0.98);
  EXPECT_GT(c.precision, 0.99);
}

TEST(BallPivoting, InconsistentNormalsAreReported) {
  PointCloud cloud = sphere_points(3000, {0, 0, 0}, 4);
  EXPECT_LT(ball_pivoting(cloud).flipped_normals, 0.01);
  std::mt19937 rng(9);
  for (auto& n : cloud.normals) {
    if (rng() % 2) n = -n;
  }
  const BallPivotingResult r = ball_pivoting(cloud);
  EXPECT_GT(r.flipped_normals, kInconsistentNormals);
  EXPECT_NEAR(r.flipped_normals, 0.5, 0.1);
}

TEST(BallPivoting, SameTrianglesWhateverTheThreadCount) {
  const PointCloud cloud = sphere_points(3000, {0, 0, 0}, 7);
  set_thread_limit(1);
  const BallPivotingResult one = ball_pivoting(cloud);
  set_thread_limit(0);
  EXPECT_EQ(ball_pivoting(cloud).mesh.triangles, one.mesh.triangles);
}

TEST(BallPivoting, BadInputIsOneClearError) {
  PointCloud no_normals = sphere_points(100, {0, 0, 0}, 1);
  no_normals.normals.clear();
  try {
    ball_pivoting(no_normals);
    ADD_FAILURE() << "no error";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("features.normals"), std::string::npos) << e.what();
  }
  const PointCloud ok = sphere_points(100, {0, 0, 0}, 1);
  EXPECT_THROW(ball_pivoting(ok, {.radii = {0.2, 0.1}}), InvalidArgument);
  EXPECT_THROW(ball_pivoting(ok, {.radii = {-1}}), InvalidArgument);
  PointCloud two = ok;
  two.points.resize(2);
  two.normals.resize(2);
  two.set_unorganized();
  EXPECT_THROW(ball_pivoting(two), InvalidArgument);
}

// The hostile review's cases: a ball wider than the cloud (its cost grows with the radius
// squared), one that underflows, and duplicates that make the automatic spacing 0.
TEST(BallPivoting, RadiiOutsideTheCloudsScaleAreRefused) {
  const PointCloud ok = sphere_points(100, {0, 0, 0}, 1);  // diagonal 2 sqrt(3)
  const auto message = [&](const PointCloud& c, std::vector<double> radii) -> std::string {
    try {
      ball_pivoting(c, {.radii = std::move(radii)});
    } catch (const InvalidArgument& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(message(ok, {3.0, 4.0}).find("larger than the cloud's bounding-box diagonal"),
            std::string::npos);
  EXPECT_NE(message(ok, {1e-300}).find("below a millionth"), std::string::npos);
  PointCloud dups = ok;
  dups.points.insert(dups.points.end(), ok.points.begin(), ok.points.end());
  dups.normals.insert(dups.normals.end(), ok.normals.begin(), ok.normals.end());
  dups.set_unorganized();
  EXPECT_NE(message(dups, {}).find("duplicate points"), std::string::npos);
  EXPECT_FALSE(ball_pivoting(dups, {.radii = {0.5}}).mesh.triangles.empty());
}

}  // namespace
}  // namespace cloudforge
