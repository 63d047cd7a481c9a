// Screened Poisson on analytic shapes sampled with their true normals: a sphere comes back
// closed (every edge in two faces, once each way), outward, on the radius, with the analytic
// area and volume; a cube keeps its area; trimming removes the surface bridged over a hole and
// nothing else; the memory estimate refuses what would not fit; same mesh on 1 and all threads.
#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <utility>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/io/io.hpp"
#include "cloudforge/stats/mesh_distance.hpp"
#include "cloudforge/surface/ball_pivoting.hpp"
#include "cloudforge/surface/poisson.hpp"
#include "cloudforge/synth/mesh_sampling.hpp"
#include "support/meshes.hpp"
#include "support/test_support.hpp"

namespace cloudforge {
namespace {

struct Edges {
  std::size_t boundary = 0, non_manifold = 0, unpaired = 0;
};

Edges edges(const TriangleMesh& m) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed, undirected;
  for (const Triangle& f : m.triangles) {
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = f[k], b = f[(k + 1) % 3];
      ++directed[{a, b}];
      ++undirected[{std::min(a, b), std::max(a, b)}];
    }
  }
  Edges e;
  for (const auto& [key, n] : undirected) {
    e.boundary += n == 1;
    e.non_manifold += n > 2;
  }
  for (const auto& [key, n] : directed) {
    e.unpaired += n != 1 || !directed.contains({key.second, key.first});
  }
  return e;
}

void expect_closed(const TriangleMesh& m) {
  const Edges e = edges(m);
  EXPECT_EQ(e.boundary, 0U);
  EXPECT_EQ(e.non_manifold, 0U);
  EXPECT_EQ(e.unpaired, 0U);
}

double area(const TriangleMesh& m) {
  double a = 0;
  for (const Triangle& f : m.triangles) {
    const Eigen::Vector3d p = m.vertices[f[0]].cast<double>(), q = m.vertices[f[1]].cast<double>(),
                          r = m.vertices[f[2]].cast<double>();
    a += (q - p).cross(r - p).norm() / 2;
  }
  return a;
}

double volume(const TriangleMesh& m) {
  double v = 0;
  for (const Triangle& f : m.triangles) {
    v += m.vertices[f[0]].cast<double>().dot(
             m.vertices[f[1]].cast<double>().cross(m.vertices[f[2]].cast<double>())) /
         6;
  }
  return v;
}

const Eigen::Vector3f kCentre(0.013f, -0.021f, 0.007f);  // off the octree's symmetry

PointCloud sphere_cloud(std::size_t n, float radius = 1) {
  TriangleMesh sphere = test::icosphere(6, radius);
  for (auto& v : sphere.vertices) v += kCentre;
  return sample_mesh_surface(sphere, n, 7);
}

TEST(Poisson, SphereIsClosedOutwardOnTheRadiusWithItsAreaAndVolume) {
  const PoissonResult r = poisson_reconstruction(sphere_cloud(30000), {.depth = 7});
  const TriangleMesh& m = r.mesh;
  ASSERT_GT(m.triangles.size(), 10000U);
  expect_closed(m);
  double worst = 0;
  for (const auto& v : m.vertices) {
    worst = std::max(worst, double(std::abs((v - kCentre).norm() - 1)));
  }
  // Cells are 2.2 / 128 = 0.017 across: the surface stays within 0.3 of one.
  EXPECT_LT(worst, 0.005);
  std::size_t inward = 0;
  for (const Triangle& f : m.triangles) {
    const Eigen::Vector3f a = m.vertices[f[0]], b = m.vertices[f[1]], c = m.vertices[f[2]];
    inward += (b - a).cross(c - a).dot((a + b + c) / 3 - kCentre) <= 0;
  }
  EXPECT_EQ(inward, 0U);
  // Tetrahedral pieces fold a little about the true surface: the area is slightly above.
  EXPECT_NEAR(area(m), 4 * M_PI, 0.015 * 4 * M_PI);
  EXPECT_NEAR(volume(m), 4 * M_PI / 3, 0.003 * 4 * M_PI / 3);
  EXPECT_EQ(m.vertex_normals.size(), m.vertices.size());
  const Attribute* density = m.vertex_extra.find("density");
  ASSERT_NE(density, nullptr);
  EXPECT_EQ(density->element_count(), m.vertices.size());
  // Adaptive: depth 5 complete, depth 7 only a band around the surface.
  EXPECT_EQ(r.nodes_per_depth[5], std::size_t{1} << 15);
  EXPECT_LT(r.nodes_per_depth[7], (std::size_t{1} << 21) / 4);
  for (int d = 5; d <= 7; ++d) EXPECT_LT(r.residuals[std::size_t(d)], 1e-3) << d;
  EXPECT_EQ(r.samples, 30000U);
  EXPECT_NEAR(r.iso_value, 0, 0.05);  // chi steps by about 1 across the surface
}

TEST(Poisson, CubeKeepsItsAreaAndVolume) {
  const TriangleMesh box = test::box_mesh({-0.5f, -0.4f, -0.6f}, {0.5f, 0.6f, 0.4f});
  const PoissonResult r = poisson_reconstruction(sample_mesh_surface(box, 40000, 3), {.depth = 7});
  expect_closed(r.mesh);
  // Sharp edges and corners are rounded over about a cell (0.013): within 2%.
  EXPECT_NEAR(area(r.mesh), 6.0, 0.02 * 6);
  EXPECT_NEAR(volume(r.mesh), 1.0, 0.02);
}

TEST(Poisson, TrimRemovesTheSurfaceOverAHoleAndKeepsTheRest) {
  PointCloud holed;
  const PointCloud full = sphere_cloud(30000);
  for (std::size_t i = 0; i < full.points.size(); ++i) {
    if (full.points[i].z() - kCentre.z() > 0.85f) continue;  // a cap of 7.5% of the area
    holed.points.push_back(full.points[i]);
    holed.normals.push_back(full.normals[i]);
  }
  // A roomier cube than the samples' box (scale), so the bridge over the hole stays inside it.
  const PoissonResult closed = poisson_reconstruction(holed, {.depth = 7, .scale = 1.3});
  const PoissonResult trimmed =
      poisson_reconstruction(holed, {.depth = 7, .scale = 1.3, .trim = 0.25});
  expect_closed(closed.mesh);
  const auto count = [](const TriangleMesh& m, float lo, float hi) {
    std::size_t n = 0;
    for (const Triangle& f : m.triangles) {
      const float z =
          (m.vertices[f[0]].z() + m.vertices[f[1]].z() + m.vertices[f[2]].z()) / 3 - kCentre.z();
      n += z >= lo && z < hi;
    }
    return n;
  };
  EXPECT_GT(count(closed.mesh, 0.95f, 2), 500U);  // Poisson bridges the hole
  EXPECT_EQ(count(trimmed.mesh, 0.95f, 2), 0U);   // trimming removes the bridge
  EXPECT_EQ(count(trimmed.mesh, -2, 0.75f), count(closed.mesh, -2, 0.75f));  // and nothing else
  EXPECT_EQ(trimmed.trimmed_faces, closed.mesh.triangles.size() - trimmed.mesh.triangles.size());
  const Edges e = edges(trimmed.mesh);
  EXPECT_GT(e.boundary, 0U);  // the hole's rim
  EXPECT_EQ(e.non_manifold, 0U);
  // Over the hole the density is near 0; on the samples near its median.
  const auto densities = closed.mesh.vertex_extra.find("density")->as<float>();
  float top = 0, bottom = 0;
  for (std::size_t i = 0; i < closed.mesh.vertices.size(); ++i) {
    const float z = closed.mesh.vertices[i].z() - kCentre.z();
    if (z > 0.97f) top = std::max(top, densities[i]);
    if (z < -0.5f) bottom = std::max(bottom, densities[i]);
  }
  EXPECT_LT(top, 0.05f * bottom);
}

TEST(Poisson, MemoryEstimateRefusesDepth16OnAMillionPoints) {
  const PoissonOptions deep{.depth = 16};
  const std::uint64_t estimate = estimate_poisson_memory(1000000, deep);
  EXPECT_GT(estimate, deep.max_memory_bytes);
  EXPECT_LT(estimate_poisson_memory(1000000, {.depth = 8}), 2ULL << 30);
  PointCloud cloud;
  cloud.points.assign(1000000, Eigen::Vector3f::Zero());
  cloud.normals.assign(1000000, Eigen::Vector3f::UnitZ());
  try {
    poisson_reconstruction(cloud, deep);
    FAIL() << "no error";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.option(), "max_memory_bytes");
    EXPECT_NE(std::string(e.what()).find(std::to_string(estimate)), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(std::to_string(deep.max_memory_bytes)), std::string::npos);
  }
}

TEST(Poisson, SameMeshWhateverTheThreadCount) {
  const PointCloud cloud = sphere_cloud(20000);
  set_thread_limit(1);
  const PoissonResult one = poisson_reconstruction(cloud, {.depth = 7});
  set_thread_limit(0);
  const PoissonResult all = poisson_reconstruction(cloud, {.depth = 7});
  EXPECT_TRUE(one.mesh.identical_to(all.mesh));
  EXPECT_EQ(one.iso_value, all.iso_value);
}

TEST(Poisson, BadInputIsRefusedOrSkipped) {
  PointCloud cloud = sphere_cloud(5000);
  PointCloud bare;
  bare.points = cloud.points;
  try {
    poisson_reconstruction(bare);
    FAIL() << "no error";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find(
                  "needs normals: run features.normals (cloudforge normals) first"),
              std::string::npos)
        << e.what();
  }
  // NaN points, NaN and zero normals are skipped; the rest still gives a closed sphere.
  cloud.points.push_back(Eigen::Vector3f::Constant(NAN));
  cloud.normals.push_back(Eigen::Vector3f::UnitX());
  cloud.points.push_back(Eigen::Vector3f(5, 5, 5));
  cloud.normals.push_back(Eigen::Vector3f::Zero());
  cloud.points.push_back(Eigen::Vector3f(-5, 5, 5));
  cloud.normals.push_back(Eigen::Vector3f(NAN, 0, 0));
  const PoissonResult r = poisson_reconstruction(cloud, {.depth = 6});
  EXPECT_EQ(r.skipped, 3U);
  expect_closed(r.mesh);
  for (const auto& v : r.mesh.vertices) EXPECT_LT((v - kCentre).norm(), 1.1f);

  PointCloud two;
  two.points = {Eigen::Vector3f::Zero(), Eigen::Vector3f::UnitX(), Eigen::Vector3f::Constant(NAN)};
  two.normals.assign(3, Eigen::Vector3f::UnitZ());
  EXPECT_THROW(poisson_reconstruction(two), InvalidArgument);
  for (const PoissonOptions& o :
       {PoissonOptions{.depth = 0}, PoissonOptions{.depth = 17}, PoissonOptions{.full_depth = 9},
        PoissonOptions{.screening = -1}, PoissonOptions{.scale = 0.5}, PoissonOptions{.band = 0},
        PoissonOptions{.max_iterations = 0}, PoissonOptions{.tolerance = 0},
        PoissonOptions{.trim = 1}}) {
    EXPECT_THROW(poisson_reconstruction(cloud, o), InvalidArgument);
  }
}

// The hostile review's cases: normals of length 1e20 (their float squared norm overflows) are
// used, and normals flipped at random are reported.
TEST(Poisson, LongNormalsAreUsedAndFlippedOnesReported) {
  PointCloud c = sphere_cloud(4000);
  const PoissonResult ok = poisson_reconstruction(c, {.depth = 5, .full_depth = 4});
  EXPECT_LT(ok.flipped_normals, kInconsistentNormals);
  PointCloud longer = c;
  for (auto& n : longer.normals) n *= 1e20f;
  const PoissonResult r = poisson_reconstruction(longer, {.depth = 5, .full_depth = 4});
  EXPECT_EQ(r.samples, c.size());
  EXPECT_EQ(r.mesh.triangles, ok.mesh.triangles);
  PointCloud flipped = c;
  for (std::size_t i = 0; i < flipped.size(); i += 2) flipped.normals[i] = -flipped.normals[i];
  EXPECT_GT(poisson_reconstruction(flipped, {.depth = 5, .full_depth = 4}).flipped_normals,
            kInconsistentNormals);
}

TEST(Poisson, BunnyFromDataIsClosedAndNearTheTrueSurface) {
  CLOUDFORGE_REQUIRE_DATA(path, "meshes/stanford-bunny.obj");
  const TriangleMesh truth = read_mesh(path);
  const PoissonResult r = poisson_reconstruction(sample_mesh_surface(truth, 20000, 5));
  expect_closed(r.mesh);  // the bunny's holes are bridged
  const ChamferResult c = chamfer_to_mesh(r.mesh.to_point_cloud(), truth);
  // Measured 1.31e-4 m with the vertices as the cloud (bunny diagonal 0.25 m, depth-8 cells
  // 0.67 mm): 1.5 times that.
  EXPECT_LT(c.chamfer, 2.0e-4);
}

}  // namespace
}  // namespace cloudforge
