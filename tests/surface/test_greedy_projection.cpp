// Greedy projection against surfaces whose answer is known: a jittered plane is one upward sheet
// of its area, a sphere closes to 4 pi r^2 facing its normals, every triangle keeps the angle and
// edge limits, the bunny lands on its mesh; bad input is one clear error.
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <random>
#include <string>
#include <utility>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/io/io.hpp"
#include "cloudforge/stats/mesh_distance.hpp"
#include "cloudforge/surface/greedy_projection.hpp"
#include "cloudforge/synth/mesh_sampling.hpp"
#include "support/meshes.hpp"
#include "support/test_support.hpp"

namespace cloudforge {
namespace {

// n points evenly spread over the sphere of `radius` about the origin (a Fibonacci lattice, as
// even as a scan), normals radial (outward).
PointCloud sphere_points(std::size_t n, float radius) {
  PointCloud c;
  const double golden = M_PI * (3 - std::sqrt(5.0));
  for (std::size_t i = 0; i < n; ++i) {
    const double z = 1 - (2 * static_cast<double>(i) + 1) / static_cast<double>(n);
    const double ring = std::sqrt(1 - z * z), phi = golden * static_cast<double>(i);
    const Eigen::Vector3f normal =
        Eigen::Vector3d(ring * std::cos(phi), ring * std::sin(phi), z).cast<float>();
    c.points.push_back(radius * normal);
    c.normals.push_back(normal);
  }
  c.set_unorganized();
  return c;
}

// A 60 x 60 grid of spacing 1 in z = 0, each point moved up to 0.2 in x and y; normals +z.
PointCloud jittered_plane() {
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
  return c;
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

// Undirected edge -> triangles using it; a directed edge used twice fails the test.
std::map<std::pair<std::uint32_t, std::uint32_t>, int> edge_use(const TriangleMesh& m) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> use, directed;
  for (const auto& t : m.triangles) {
    for (int e = 0; e < 3; ++e) {
      const std::uint32_t a = t[e], b = t[(e + 1) % 3];
      EXPECT_EQ(++directed[std::make_pair(a, b)], 1)
          << "directed edge " << a << "->" << b << " twice";
      ++use[{std::min(a, b), std::max(a, b)}];
    }
  }
  return use;
}

// Every edge at most `max_edge`, and every corner angle within [min, max] degrees except in
// triangles that close a three-sided hole (all their edges shared), which are added whatever
// their angles (the soft part of the limits): at most 8% of the triangles (5.4% measured on the
// jittered plane).
void expect_limits(const TriangleMesh& m, double min_deg, double max_deg, double max_edge) {
  const auto use = edge_use(m);
  const auto shared = [&](std::uint32_t a, std::uint32_t b) {
    return use.at({std::min(a, b), std::max(a, b)}) == 2;
  };
  double longest = 0;
  std::size_t outside = 0;
  for (const auto& t : m.triangles) {
    bool within = true;
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector3d p = m.vertices[t[i]].cast<double>();
      const Eigen::Vector3d a = m.vertices[t[(i + 1) % 3]].cast<double>() - p;
      const Eigen::Vector3d b = m.vertices[t[(i + 2) % 3]].cast<double>() - p;
      const double deg = std::atan2(a.cross(b).norm(), a.dot(b)) * 180 / M_PI;
      within &= deg >= min_deg - 1e-4 && deg <= max_deg + 1e-4;
      longest = std::max(longest, a.norm());
    }
    if (within) continue;
    ++outside;
    ASSERT_TRUE(shared(t[0], t[1]) && shared(t[1], t[2]) && shared(t[2], t[0]))
        << "a triangle outside the angle limits that closes no hole";
  }
  std::printf("  %zu of %zu triangles close holes outside the angle limits\n", outside,
              m.triangles.size());
  EXPECT_LE(outside, m.triangles.size() * 8 / 100);
  EXPECT_LE(longest, max_edge * (1 + 1e-6));
}

TEST(GreedyProjection, AJitteredPlaneIsOneUpwardSheetOfItsArea) {
  const PointCloud c = jittered_plane();
  const GreedyProjectionResult r = greedy_projection(c, {.search_radius = 3});
  std::printf("plane: %zu triangles, %zu patches, area %.1f of %.1f, %zu free, %zu boundary\n",
              r.mesh.triangles.size(), r.patches, area(r.mesh), 59.0 * 59.0, r.free, r.boundary);
  EXPECT_NEAR(area(r.mesh), 59.0 * 59.0, 0.03 * 59 * 59);
  EXPECT_LE(r.patches, 3u);
  expect_limits(r.mesh, 10, 120, 3);
  for (const auto& t : r.mesh.triangles) {
    const Eigen::Vector3f a = r.mesh.vertices[t[0]];
    ASSERT_GT((r.mesh.vertices[t[1]] - a).cross(r.mesh.vertices[t[2]] - a).z(), 0);
  }
  for (const auto& [e, n] : edge_use(r.mesh)) ASSERT_LE(n, 2);
  EXPECT_EQ(r.completed + r.boundary + r.free, c.size());
}

TEST(GreedyProjection, TighterAngleLimitsHold) {
  const PointCloud c = jittered_plane();
  const GreedyProjectionResult r = greedy_projection(
      c, {.search_radius = 2.5, .minimum_angle_deg = 25, .maximum_angle_deg = 100});
  EXPECT_GT(area(r.mesh), 0.5 * 59 * 59);
  expect_limits(r.mesh, 25, 100, 2.5);
}

TEST(GreedyProjection, ASphereClosesFacingItsNormals) {
  const PointCloud c = sphere_points(8000, 2.0f);
  const GreedyProjectionResult r = greedy_projection(c);
  const double truth = 4 * M_PI * 4;
  std::printf(
      "sphere: %zu triangles, %zu patches, area %.3f of %.3f, %zu open edges, radius %.3f\n",
      r.mesh.triangles.size(), r.patches, area(r.mesh), truth, r.boundary_edges, r.search_radius);
  EXPECT_NEAR(area(r.mesh), truth, 0.03 * truth);
  expect_limits(r.mesh, 10, 120, r.search_radius);
  std::size_t open = 0;
  for (const auto& [e, n] : edge_use(r.mesh)) {
    ASSERT_LE(n, 2);
    open += n == 1;
  }
  EXPECT_EQ(open, r.boundary_edges);
  for (const auto& t : r.mesh.triangles) {
    const Eigen::Vector3f a = r.mesh.vertices[t[0]];
    const Eigen::Vector3f n =
        (r.mesh.vertices[t[1]] - a).cross(r.mesh.vertices[t[2]] - a).normalized();
    const Eigen::Vector3f corners =
        (c.normals[t[0]] + c.normals[t[1]] + c.normals[t[2]]).normalized();
    ASSERT_GT(n.dot(corners), 0.9) << "a face against its points' normals";
  }
}

TEST(GreedyProjection, FlippedNormalsStillGiveOneOrientedSurface) {
  PointCloud c = sphere_points(6000, 1.0f);
  std::mt19937 rng(9);
  for (auto& n : c.normals) {
    if (rng() % 2) n = -n;
  }
  const GreedyProjectionResult r = greedy_projection(c);
  EXPECT_NEAR(area(r.mesh), 4 * M_PI, 0.03 * 4 * M_PI);
  for (const auto& [e, n] : edge_use(r.mesh)) ASSERT_LE(n, 2);
  // Each patch is wound one way; consistent_vertex_ordering winds each face by its corners'
  // normals instead, which here point both ways.
  const GreedyProjectionResult ordered = greedy_projection(c, {.consistent_vertex_ordering = true});
  for (const auto& t : ordered.mesh.triangles) {
    const Eigen::Vector3f a = c.points[t[0]];
    const Eigen::Vector3f sum = c.normals[t[0]] + c.normals[t[1]] + c.normals[t[2]];
    ASSERT_GE((c.points[t[1]] - a).cross(c.points[t[2]] - a).dot(sum), 0);
  }
  // With consistent normals required, a neighbour pointing the other way is never connected.
  const GreedyProjectionResult strict = greedy_projection(c, {.normal_consistency = true});
  for (const auto& t : strict.mesh.triangles) {
    ASSERT_GT(c.normals[t[0]].dot(c.normals[t[1]]), 0);
    ASSERT_GT(c.normals[t[0]].dot(c.normals[t[2]]), 0);
  }
}

TEST(GreedyProjection, TheBunnyLandsOnItsMesh) {
  CLOUDFORGE_REQUIRE_DATA(bunny, "meshes/stanford-bunny.obj");
  const TriangleMesh truth = read_mesh(bunny);
  const PointCloud cloud = sample_mesh_surface(truth, 20000, 5);
  // Uniform random samples: the radius (the longest edge) at about 5 x their mean spacing.
  const GreedyProjectionResult r = greedy_projection(cloud, {.search_radius = 0.004});
  const PointCloud on_ours = sample_mesh_surface(r.mesh, 50000, 6);
  const ChamferResult c = chamfer_to_mesh(on_ours, truth, {.mesh_samples = 50000});
  std::printf(
      "bunny: %zu triangles, %zu patches, %zu open edges, %zu free, radius %.4g, "
      "chamfer %.4g (to %.4g, from %.4g)\n",
      r.mesh.triangles.size(), r.patches, r.boundary_edges, r.free, r.search_radius, c.chamfer,
      c.cloud_to_mesh, c.mesh_to_cloud);
  // Measured chamfer 3.64e-4 m and 1331 free points (see the printout): bounds about 1.5x that.
  EXPECT_LT(c.chamfer, 5.5e-4);
  EXPECT_LT(r.free, 2000u);
}

TEST(GreedyProjection, SameMeshWhateverTheThreadCount) {
  const PointCloud c = sphere_points(4000, 1.0f);
  set_thread_limit(1);
  const GreedyProjectionResult one = greedy_projection(c);
  set_thread_limit(0);
  EXPECT_EQ(greedy_projection(c).mesh.triangles, one.mesh.triangles);
}

TEST(GreedyProjection, NonFinitePointsAreSkipped) {
  PointCloud c = jittered_plane();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t i = 0; i < c.size(); i += 97) c.points[i].x() = nan;
  for (std::size_t i = 5; i < c.size(); i += 101) c.normals[i] = {nan, nan, nan};
  const GreedyProjectionResult r = greedy_projection(c, {.search_radius = 3});
  EXPECT_NEAR(area(r.mesh), 59.0 * 59.0, 0.05 * 59 * 59);
  for (const auto& t : r.mesh.triangles) {
    for (const std::uint32_t v : t) {
      ASSERT_TRUE(is_finite(c.points[v]) && is_finite(c.normals[v])) << v;
    }
  }
}

void expect_option_error(const GreedyProjectionOptions& o, const std::string& option) {
  const PointCloud c = sphere_points(100, 1.0f);
  try {
    greedy_projection(c, o);
    ADD_FAILURE() << "no error for " << option;
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.option(), option) << e.what();
  }
}

TEST(GreedyProjection, BadInputIsOneClearError) {
  expect_option_error({.mu = 0}, "mu");
  expect_option_error({.mu = std::nan("")}, "mu");
  expect_option_error({.search_radius = -1}, "search_radius");
  expect_option_error({.search_radius = INFINITY}, "search_radius");
  expect_option_error({.maximum_nearest_neighbors = 2}, "maximum_nearest_neighbors");
  expect_option_error({.maximum_surface_angle_deg = 0}, "maximum_surface_angle_deg");
  expect_option_error({.maximum_surface_angle_deg = 181}, "maximum_surface_angle_deg");
  expect_option_error({.minimum_angle_deg = 60}, "minimum_angle_deg");
  expect_option_error({.minimum_angle_deg = -1}, "minimum_angle_deg");
  expect_option_error({.maximum_angle_deg = 60}, "maximum_angle_deg");
  expect_option_error({.maximum_angle_deg = 180}, "maximum_angle_deg");

  PointCloud no_normals = sphere_points(100, 1.0f);
  no_normals.normals.clear();
  try {
    greedy_projection(no_normals);
    ADD_FAILURE() << "no error";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("run features.normals (cloudforge normals) first"),
              std::string::npos)
        << e.what();
  }
  PointCloud two = sphere_points(100, 1.0f);
  for (std::size_t i = 2; i < two.size(); ++i) two.points[i].x() = NAN;
  EXPECT_THROW(greedy_projection(two), InvalidArgument);
  PointCloud same(two);
  same.points.assign(same.size(), Eigen::Vector3f(1, 2, 3));
  EXPECT_THROW(greedy_projection(same), InvalidArgument);
  EXPECT_THROW(greedy_projection(PointCloud{}), InvalidArgument);
}

}  // namespace
}  // namespace cloudforge
