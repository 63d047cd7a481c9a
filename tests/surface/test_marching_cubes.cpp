// marching_cubes on analytic signed distances: the sphere and the torus give closed, consistently
// oriented meshes (every edge in exactly two faces, once each way) of Euler characteristic 2 and
// 0, vertices within the linear-interpolation bound of the true surface, outward faces and the
// analytic volume within 1%; unknown samples and the grid border open the surface, never crack it.
#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/surface/marching_cubes.hpp"

namespace cloudforge {
namespace {

struct Topology {
  std::size_t vertices_used = 0, edges = 0, faces = 0;
  std::size_t boundary_edges = 0;       // in one face only
  std::size_t non_manifold_edges = 0;   // in three or more
  std::size_t unpaired_directions = 0;  // a directed edge twice over or without its reverse
  long euler() const { return long(vertices_used) - long(edges) + long(faces); }
};

Topology topology(const TriangleMesh& m) {
  Topology t;
  t.faces = m.triangles.size();
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed, undirected;
  std::vector<bool> used(m.vertices.size(), false);
  for (const Triangle& f : m.triangles) {
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = f[k], b = f[(k + 1) % 3];
      ++directed[{a, b}];
      ++undirected[{std::min(a, b), std::max(a, b)}];
      used[a] = true;
    }
  }
  t.vertices_used = std::size_t(std::count(used.begin(), used.end(), true));
  t.edges = undirected.size();
  for (const auto& [e, n] : undirected) {
    t.boundary_edges += n == 1;
    t.non_manifold_edges += n > 2;
  }
  for (const auto& [e, n] : directed) {
    t.unpaired_directions += n != 1 || !directed.contains({e.second, e.first});
  }
  return t;
}

void expect_closed(const TriangleMesh& m, long euler) {
  const Topology t = topology(m);
  EXPECT_EQ(t.boundary_edges, 0U);
  EXPECT_EQ(t.non_manifold_edges, 0U);
  EXPECT_EQ(t.unpaired_directions, 0U);
  EXPECT_EQ(t.vertices_used, m.vertices.size());
  EXPECT_EQ(t.euler(), euler);
}

double volume(const TriangleMesh& m) {
  double v = 0;
  for (const Triangle& f : m.triangles) {
    const Eigen::Vector3d a = m.vertices[f[0]].cast<double>(), b = m.vertices[f[1]].cast<double>(),
                          c = m.vertices[f[2]].cast<double>();
    v += a.dot(b.cross(c)) / 6;
  }
  return v;
}

// Faces whose normal points against `outward` at their centroid.
template <typename Outward>
std::size_t inward_faces(const TriangleMesh& m, Outward outward) {
  std::size_t n = 0;
  for (const Triangle& f : m.triangles) {
    const Eigen::Vector3d a = m.vertices[f[0]].cast<double>(), b = m.vertices[f[1]].cast<double>(),
                          c = m.vertices[f[2]].cast<double>();
    const Eigen::Vector3d normal = (b - a).cross(c - a);
    if (normal.norm() < 1e-12) continue;  // no direction to check
    n += normal.dot(outward((a + b + c) / 3)) <= 0;
  }
  return n;
}

const Eigen::Vector3d kCentre(0.013, -0.021, 0.007);  // off the lattice's symmetry

// The unit sphere's signed distance about kCentre on a grid reaching `reach` from the origin.
ScalarGrid sphere_grid(double reach, double h) {
  const auto n = static_cast<std::size_t>(std::ceil(2 * reach / h)) + 1;
  return sample_scalar_grid(Eigen::Vector3d::Constant(-reach), h, {n, n, n},
                            [](const Eigen::Vector3d& p) { return (p - kCentre).norm() - 1.0; });
}

TEST(MarchingCubes, SphereIsClosedOutwardAccurateAndHoldsItsVolume) {
  const double h = 0.05, r = 1.0;
  const TriangleMesh m = marching_cubes(sphere_grid(r + 0.3, h));
  ASSERT_GT(m.triangles.size(), 10000U);
  expect_closed(m, 2);
  // Linear interpolation along an edge of length L <= sqrt(3) h misses the zero of |p - c| - r
  // by at most L^2 / (8 (r - L)) (its second derivative along the edge is below 1 / (r - L)).
  const double L = std::sqrt(3.0) * h, bound = L * L / (8 * (r - L)) + 1e-5;
  double worst = 0;
  for (const auto& v : m.vertices) {
    worst = std::max(worst, std::abs((v.cast<double>() - kCentre).norm() - r));
  }
  EXPECT_LT(worst, bound);
  EXPECT_EQ(
      inward_faces(m, [](const Eigen::Vector3d& p) -> Eigen::Vector3d { return p - kCentre; }), 0U);
  EXPECT_NEAR(volume(m), 4 * M_PI / 3, 0.01 * 4 * M_PI / 3);
  // One vertex per crossed edge: no two vertices at the same place.
  std::vector<Eigen::Vector3f> sorted = m.vertices;
  std::sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) {
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
  });
  EXPECT_EQ(std::adjacent_find(sorted.begin(), sorted.end()), sorted.end());
}

TEST(MarchingCubes, TorusIsClosedWithEulerZero) {
  const double R = 1.0, r = 0.35, h = 0.04;
  const auto sdf = [=](const Eigen::Vector3d& p) {
    return std::hypot(std::hypot(p.x(), p.y()) - R, p.z()) - r;
  };
  const Eigen::Vector3d lo(-1.5, -1.5, -0.5);
  const ScalarGrid grid = sample_scalar_grid(lo, h, {76, 76, 26}, sdf);
  const TriangleMesh m = marching_cubes(grid);
  expect_closed(m, 0);
  const double L = std::sqrt(3.0) * h, bound = L * L / 8 * (1 / (r - L) + 1 / (R - r - L)) + 1e-5;
  double worst = 0;
  for (const auto& v : m.vertices) worst = std::max(worst, std::abs(sdf(v.cast<double>())));
  EXPECT_LT(worst, bound);
  // Outward: along the SDF's gradient, the direction from the tube's core circle.
  EXPECT_EQ(inward_faces(m,
                         [=](const Eigen::Vector3d& p) {
                           const Eigen::Vector3d core =
                               R * Eigen::Vector3d(p.x(), p.y(), 0).normalized();
                           return Eigen::Vector3d(p - core);
                         }),
            0U);
  const double analytic = 2 * M_PI * M_PI * R * r * r;
  EXPECT_NEAR(volume(m), analytic, 0.01 * analytic);
}

TEST(MarchingCubes, IsoSelectsTheLevelSet) {
  const TriangleMesh m = marching_cubes(sphere_grid(1.6, 0.05), 0.25);
  expect_closed(m, 2);
  const double analytic = 4 * M_PI / 3 * std::pow(1.25, 3);
  EXPECT_NEAR(volume(m), analytic, 0.01 * analytic);
}

TEST(MarchingCubes, SamplesExactlyAtIsoStayManifold) {
  // The cube |p|_inf = 1 with samples on its faces (h = 0.25 from -1.5): every crossed edge ends
  // on such a sample, which counts as above iso, so every vertex sits on one (many coincide) and
  // the surface is still one closed manifold.
  const ScalarGrid grid =
      sample_scalar_grid(Eigen::Vector3d::Constant(-1.5), 0.25, {13, 13, 13},
                         [](const Eigen::Vector3d& p) { return p.cwiseAbs().maxCoeff() - 1.0; });
  const TriangleMesh m = marching_cubes(grid);
  expect_closed(m, 2);
  for (const auto& v : m.vertices) ASSERT_EQ(v.cwiseAbs().maxCoeff(), 1.0f);
  // Faces span samples of the cube's surface: inside the cube, cutting at most the one-cell
  // prisms along its 12 edges (2 x 0.25^2 / 2 each).
  EXPECT_LE(volume(m), 8 + 1e-9);
  EXPECT_GE(volume(m), 8 - 12 * 2 * 0.25 * 0.25 / 2);
}

TEST(MarchingCubes, UnknownSamplesAndTheBorderOpenButNeverCrack) {
  ScalarGrid grid = sphere_grid(1.3, 0.05);
  // A slab of unknown samples through the middle of the sphere.
  for (std::size_t z = 0; z < grid.dims[2]; ++z) {
    for (std::size_t y = 0; y < grid.dims[1]; ++y) {
      for (std::size_t x = 0; x < grid.dims[0]; ++x) {
        if (std::abs(grid.position(x, y, z).z()) < 0.1) grid.values[grid.index(x, y, z)] = NAN;
      }
    }
  }
  const TriangleMesh holed = marching_cubes(grid);
  Topology t = topology(holed);
  EXPECT_GT(t.boundary_edges, 0U);
  EXPECT_EQ(t.non_manifold_edges, 0U);
  EXPECT_EQ(t.vertices_used, holed.vertices.size());  // no vertex left on an unused edge
  EXPECT_EQ(t.euler(), 2);                            // two caps, each a disc (1 + 1)
  for (const auto& v : holed.vertices) EXPECT_GE(std::abs(v.z()), 0.05f);

  // A sphere larger than the grid: open at the border, still a manifold with boundary.
  const ScalarGrid small =
      sample_scalar_grid(Eigen::Vector3d::Constant(-0.8), 0.05, {33, 33, 33},
                         [](const Eigen::Vector3d& p) { return (p - kCentre).norm() - 1.0; });
  t = topology(marching_cubes(small));
  EXPECT_GT(t.boundary_edges, 0U);
  EXPECT_EQ(t.non_manifold_edges, 0U);
}

TEST(MarchingCubes, SameMeshWhateverTheThreadCount) {
  const ScalarGrid grid = sphere_grid(1.3, 0.04);
  set_thread_limit(1);
  const TriangleMesh one = marching_cubes(grid);
  set_thread_limit(0);
  EXPECT_TRUE(one.identical_to(marching_cubes(grid)));
}

TEST(MarchingCubes, RefusesBadInput) {
  ScalarGrid grid = sphere_grid(1.3, 0.25);
  const auto option = [](const ScalarGrid& g, double iso) {
    try {
      marching_cubes(g, iso);
    } catch (const InvalidArgument& e) {
      return e.option();
    }
    return std::string("no throw");
  };
  EXPECT_EQ(option(grid, NAN), "iso");
  ScalarGrid bad = grid;
  bad.voxel_size = 0;
  EXPECT_EQ(option(bad, 0), "voxel_size");
  bad = grid;
  bad.values.pop_back();
  EXPECT_EQ(option(bad, 0), "values");
  bad = grid;
  bad.origin.x() = INFINITY;
  EXPECT_EQ(option(bad, 0), "origin");
  bad = grid;
  bad.dims = {std::size_t(1) << 40, std::size_t(1) << 40, 2};
  EXPECT_EQ(option(bad, 0), "dims");
  // Fewer than two samples along an axis: no cubes, an empty mesh.
  const ScalarGrid flat = sample_scalar_grid(Eigen::Vector3d::Zero(), 1, {5, 5, 1},
                                             [](const Eigen::Vector3d& p) { return p.x() - 2.5; });
  EXPECT_TRUE(marching_cubes(flat).empty());
  EXPECT_THROW(
      sample_scalar_grid(Eigen::Vector3d::Zero(), -1, {2, 2, 2}, [](const auto&) { return 0.0; }),
      InvalidArgument);
}

}  // namespace
}  // namespace cloudforge
