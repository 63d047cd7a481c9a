// Vertex clustering: a sphere stays on the sphere, a cube's corners stay at the corners, colours
// are averaged, bad options are refused.
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/mesh/simplify_clustering.hpp"
#include "mesh/mesh_checks.hpp"
#include "support/meshes.hpp"

using namespace cloudforge;

TEST(SimplifyVertexClustering, SphereStaysOnTheSphere) {
  const TriangleMesh sphere = test::icosphere(5, 1.0f);  // 20480 faces, edges ~0.02
  const VertexClusteringResult r = simplify_vertex_clustering(sphere, {.voxel_size = 0.1});
  EXPECT_LT(r.mesh.triangles.size(), sphere.triangles.size() / 5);
  EXPECT_GT(r.mesh.triangles.size(), 500u);
  EXPECT_EQ(r.faces_removed, sphere.triangles.size() - r.mesh.triangles.size());
  double worst = 0;
  for (const auto& v : r.mesh.vertices) worst = std::max(worst, std::abs(double(v.norm()) - 1));
  EXPECT_LT(worst, 0.01);
  EXPECT_NEAR(test::surface_area(r.mesh), 4 * M_PI, 0.05 * 4 * M_PI);
}

TEST(SimplifyVertexClustering, CubeCornersStayAndColoursAverage) {
  TriangleMesh cube = test::cube_grid(8);
  cube.vertex_colors.assign(cube.vertices.size(), Rgb8{200, 10, 30});
  const VertexClusteringResult r = simplify_vertex_clustering(cube, {.voxel_size = 0.3});
  EXPECT_LT(r.mesh.triangles.size(), cube.triangles.size());
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3f corner((i & 1) ? 1 : -1, (i & 2) ? 1 : -1, (i & 4) ? 1 : -1);
    double nearest = 1e9;
    for (const auto& v : r.mesh.vertices) nearest = std::min(nearest, double((v - corner).norm()));
    EXPECT_LT(nearest, 1e-5) << corner.transpose();
  }
  for (const auto& v : r.mesh.vertices) EXPECT_NEAR(v.cwiseAbs().maxCoeff(), 1.0f, 1e-5f);
  ASSERT_EQ(r.mesh.vertex_colors.size(), r.mesh.vertices.size());
  for (const Rgb8& c : r.mesh.vertex_colors) EXPECT_EQ(c, (Rgb8{200, 10, 30}));
}

TEST(SimplifyVertexClustering, BadInputIsOneInvalidArgument) {
  const TriangleMesh sphere = test::icosphere(1, 1.0f);
  EXPECT_THROW(simplify_vertex_clustering(sphere, {.voxel_size = 0}), InvalidArgument);
  EXPECT_THROW(simplify_vertex_clustering(sphere, {.voxel_size = NAN}), InvalidArgument);
  EXPECT_THROW(simplify_vertex_clustering(TriangleMesh{}, {}), InvalidArgument);
}
