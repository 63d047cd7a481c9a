// clean_mesh on meshes built broken on purpose: duplicated and nearly coincident vertices,
// degenerate, duplicate and non-finite faces, unused vertices, fins and bow-ties.
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/mesh/clean.hpp"
#include "mesh/mesh_checks.hpp"
#include "support/meshes.hpp"

using namespace cloudforge;

namespace {

// The mesh with every face given its own three vertices (a triangle soup), each moved by up to
// `jitter` metres.
TriangleMesh soup(const TriangleMesh& m, float jitter, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> offset(-jitter, jitter);
  TriangleMesh out;
  for (const Triangle& t : m.triangles) {
    Triangle s;
    for (int c = 0; c < 3; ++c) {
      s[c] = static_cast<std::uint32_t>(out.vertices.size());
      out.vertices.push_back(m.vertices[t[c]] +
                             Eigen::Vector3f(offset(rng), offset(rng), offset(rng)));
    }
    out.triangles.push_back(s);
  }
  return out;
}

}  // namespace

TEST(CleanMesh, MergesATriangleSoupBackIntoAClosedBox) {
  const TriangleMesh box = test::box_mesh({0, 0, 0}, {1, 1, 1});
  const CleanMeshResult exact = clean_mesh(soup(box, 0, 1));
  EXPECT_EQ(exact.mesh.vertices.size(), 8u);
  EXPECT_EQ(exact.merged_vertices, 36u - 8u);
  EXPECT_TRUE(test::closed_and_oriented(exact.mesh));
  const TriangleMesh jittered = soup(box, 1e-5f, 2);
  EXPECT_EQ(clean_mesh(jittered).merged_vertices, 0u);  // not at exactly the same place
  const CleanMeshResult near = clean_mesh(jittered, {.merge_distance = 1e-4});
  EXPECT_EQ(near.mesh.vertices.size(), 8u);
  EXPECT_EQ(near.mesh.triangles.size(), 12u);
  EXPECT_TRUE(test::closed_and_oriented(near.mesh));
  EXPECT_TRUE(near.non_manifold_edges.empty());
  EXPECT_TRUE(near.non_manifold_vertices.empty());
}

TEST(CleanMesh, RemovesDegenerateDuplicateAndUnusedParts) {
  TriangleMesh m = test::box_mesh({0, 0, 0}, {1, 1, 1});  // 8 vertices, 12 faces
  m.vertices.emplace_back(0.5f, 0.0f, 0.0f);              // 8: on edge 0-1
  m.vertices.emplace_back(std::numeric_limits<float>::quiet_NaN(), 0.0f, 0.0f);  // 9
  m.vertices.emplace_back(5.0f, 5.0f, 5.0f);                                     // 10: unused
  m.triangles.push_back({0, 8, 1});                                              // zero area
  m.triangles.push_back({2, 2, 3});                                              // repeated corner
  m.triangles.push_back({0, 9, 1});       // non-finite corner
  m.triangles.push_back(m.triangles[0]);  // duplicate
  const Triangle t = m.triangles[1];
  m.triangles.push_back({t[0], t[2], t[1]});  // duplicate, other winding
  for (std::size_t v = 0; v < m.vertices.size(); ++v) {
    m.vertex_colors.push_back({static_cast<std::uint8_t>(v), 0, 0});
  }
  m.triangle_uvs.assign(3 * m.triangles.size(), Eigen::Vector2f(0.25f, 0.75f));
  const CleanMeshResult r = clean_mesh(m);
  EXPECT_EQ(r.degenerate_faces, 3u);
  EXPECT_EQ(r.duplicate_faces, 2u);
  EXPECT_EQ(r.unreferenced_vertices, 3u);
  EXPECT_EQ(r.mesh.triangles.size(), 12u);
  EXPECT_EQ(r.mesh.vertices.size(), 8u);
  EXPECT_TRUE(test::closed_and_oriented(r.mesh));
  ASSERT_EQ(r.mesh.vertex_colors.size(), 8u);
  for (std::uint32_t v = 0; v < 8; ++v) EXPECT_EQ(r.mesh.vertex_colors[v].r, v);
  EXPECT_EQ(r.mesh.triangle_uvs.size(), 36u);
  EXPECT_EQ(test::surface_area(r.mesh), 6.0);
}

TEST(CleanMesh, ReportsFinsAndBowTies) {
  TriangleMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0},  {0, -1, 0}, {0, 0, 1},  // fin on edge 0-1
                {2, 0, 0}, {3, 1, 0}, {3, -1, 0}, {1, 1, 0}};             // bow-tie at 1
  m.triangles = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}, {1, 5, 6}, {1, 7, 5}};
  const CleanMeshResult r = clean_mesh(m);
  ASSERT_EQ(r.non_manifold_edges.size(), 1u);
  EXPECT_EQ(r.non_manifold_edges[0], (std::array<std::uint32_t, 2>{0, 1}));
  // Vertex 1: the fin's faces and the separate pair 1-5-6 / 1-7-5 are two fans.
  ASSERT_EQ(r.non_manifold_vertices.size(), 1u);
  EXPECT_EQ(r.non_manifold_vertices[0], 1u);
  EXPECT_EQ(r.unreferenced_vertices, 1u);  // vertex 8
}

TEST(CleanMesh, BadInputIsOneInvalidArgument) {
  TriangleMesh m = test::box_mesh({0, 0, 0}, {1, 1, 1});
  EXPECT_THROW(clean_mesh(m, {.merge_distance = -1}), InvalidArgument);
  m.triangles[4][2] = 8;
  EXPECT_THROW(clean_mesh(m), InvalidArgument);
  EXPECT_EQ(clean_mesh(TriangleMesh{}).mesh.vertices.size(), 0u);
}
