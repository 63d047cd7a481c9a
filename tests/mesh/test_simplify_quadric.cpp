// Quadric edge collapse on shapes with known answers: a sphere stays on the sphere and closed, a
// cube keeps its corners exactly, a flat grid keeps its border and area; attributes follow the
// vertices; bad input is one InvalidArgument.
#include <algorithm>
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/mesh/mesh_normals.hpp"
#include "cloudforge/mesh/simplify_quadric.hpp"
#include "mesh/mesh_checks.hpp"
#include "support/meshes.hpp"

using namespace cloudforge;

namespace {

// Every face's normal points away from the sphere's centre.
std::size_t inward_faces(const TriangleMesh& m) {
  const std::vector<Eigen::Vector3f> normals = estimate_face_normals(m);
  std::size_t inward = 0;
  for (std::size_t f = 0; f < m.triangles.size(); ++f) {
    const Triangle& t = m.triangles[f];
    const Eigen::Vector3f centroid = (m.vertices[t[0]] + m.vertices[t[1]] + m.vertices[t[2]]) / 3;
    inward += !(normals[f].dot(centroid.normalized()) > 0.5f);
  }
  return inward;
}

}  // namespace

TEST(SimplifyQuadric, SphereStaysOnTheSphereAndClosed) {
  const TriangleMesh sphere = test::icosphere(5, 1.0f);  // 20480 faces
  const QuadricSimplifyResult r = simplify_quadric(sphere, {.target_ratio = 0.1});
  EXPECT_TRUE(r.target_reached);
  EXPECT_LE(r.mesh.triangles.size(), 2048u);
  EXPECT_GE(r.mesh.triangles.size(), 2040u);
  double worst = 0;
  for (const auto& v : r.mesh.vertices) worst = std::max(worst, std::abs(double(v.norm()) - 1));
  EXPECT_LT(worst, 0.004);  // the chord sagitta of the ~0.09 edges is ~0.001
  EXPECT_TRUE(test::closed_and_oriented(r.mesh));
  const auto edges = test::edge_uses(r.mesh).size();
  EXPECT_EQ(long(r.mesh.vertices.size()) - long(edges) + long(r.mesh.triangles.size()), 2);
  EXPECT_EQ(inward_faces(r.mesh), 0u);
  EXPECT_EQ(r.collapses, (sphere.triangles.size() - r.mesh.triangles.size()) / 2);
}

TEST(SimplifyQuadric, CubeKeepsItsCornersExactly) {
  const TriangleMesh cube = test::cube_grid(8);  // 768 faces
  const QuadricSimplifyResult r = simplify_quadric(cube, {.target_faces = 12});
  EXPECT_TRUE(r.target_reached);
  EXPECT_EQ(r.mesh.triangles.size(), 12u);  // two per side
  EXPECT_TRUE(test::closed_and_oriented(r.mesh));
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3f corner((i & 1) ? 1 : -1, (i & 2) ? 1 : -1, (i & 4) ? 1 : -1);
    bool found = false;
    for (const auto& v : r.mesh.vertices) found = found || v == corner;
    EXPECT_TRUE(found) << "corner " << corner.transpose();
  }
  for (const auto& v : r.mesh.vertices) EXPECT_NEAR(v.cwiseAbs().maxCoeff(), 1.0f, 1e-6f);
  EXPECT_NEAR(test::enclosed_volume(r.mesh), 8.0, 1e-5);
  EXPECT_NEAR(test::surface_area(r.mesh), 24.0, 1e-5);
}

TEST(SimplifyQuadric, FlatGridKeepsItsBorder) {
  const TriangleMesh grid = test::square_grid_mesh(1.0f, 20);  // 800 faces in z = 0
  const QuadricSimplifyResult r = simplify_quadric(grid, {.target_ratio = 0.1});
  EXPECT_TRUE(r.target_reached);
  EXPECT_LE(r.mesh.triangles.size(), 80u);
  EXPECT_NEAR(test::surface_area(r.mesh), 4.0, 1e-5);
  for (const auto& n : estimate_face_normals(r.mesh)) EXPECT_GT(n.z(), 0.999f);
  for (const auto& v : r.mesh.vertices) EXPECT_EQ(v.z(), 0.0f);
  // Vertices on the result's border edges lie on the square's border.
  for (const auto& [edge, uses] : test::edge_uses(r.mesh)) {
    ASSERT_LE(uses, 2);
    if (uses != 1) continue;
    for (std::uint32_t v : {edge.first, edge.second}) {
      const Eigen::Vector3f p = r.mesh.vertices[v];
      EXPECT_NEAR(std::max(std::abs(p.x()), std::abs(p.y())), 1.0f, 1e-6f) << p.transpose();
    }
  }
  int corners = 0;
  for (const auto& v : r.mesh.vertices) corners += std::abs(v.x()) == 1 && std::abs(v.y()) == 1;
  EXPECT_EQ(corners, 4);
}

TEST(SimplifyQuadric, AttributesFollowTheVertices) {
  TriangleMesh sphere = test::icosphere(4, 1.0f);
  Attribute& height =
      sphere.vertex_extra.add("height", ScalarType::Float32, 1, sphere.vertices.size());
  for (std::size_t v = 0; v < sphere.vertices.size(); ++v) {
    const Eigen::Vector3f p = sphere.vertices[v];
    sphere.vertex_colors.push_back({static_cast<std::uint8_t>(std::lround(127.5f * (p.x() + 1))),
                                    static_cast<std::uint8_t>(std::lround(127.5f * (p.y() + 1))),
                                    static_cast<std::uint8_t>(std::lround(127.5f * (p.z() + 1)))});
    sphere.vertex_normals.push_back(p.normalized());
    height.set(v, 0, p.z());
  }
  const QuadricSimplifyResult r = simplify_quadric(sphere, {.target_ratio = 0.1});
  const TriangleMesh& m = r.mesh;
  ASSERT_EQ(m.vertex_colors.size(), m.vertices.size());
  ASSERT_EQ(m.vertex_normals.size(), m.vertices.size());
  const Attribute* h = m.vertex_extra.find("height");
  ASSERT_NE(h, nullptr);
  ASSERT_EQ(h->element_count(), m.vertices.size());
  // Interpolated along collapsed edges (~0.1 long): within that of the value at the vertex.
  for (std::size_t v = 0; v < m.vertices.size(); ++v) {
    const Eigen::Vector3f p = m.vertices[v];
    EXPECT_NEAR(m.vertex_colors[v].r, 127.5f * (p.x() + 1), 16.0f);
    EXPECT_NEAR(m.vertex_colors[v].g, 127.5f * (p.y() + 1), 16.0f);
    EXPECT_NEAR(m.vertex_colors[v].b, 127.5f * (p.z() + 1), 16.0f);
    EXPECT_NEAR(m.vertex_normals[v].norm(), 1.0f, 1e-5f);
    EXPECT_GT(m.vertex_normals[v].dot(p.normalized()), 0.99f);
    EXPECT_NEAR(h->get(v), p.z(), 0.12);
  }
}

TEST(SimplifyQuadric, DeterministicAndReportsAnUnreachableTarget) {
  const TriangleMesh sphere = test::icosphere(3, 2.0f);
  const QuadricSimplifyResult a = simplify_quadric(sphere, {.target_ratio = 0.2});
  const QuadricSimplifyResult b = simplify_quadric(sphere, {.target_ratio = 0.2});
  EXPECT_TRUE(a.mesh.identical_to(b.mesh));
  // A closed surface cannot go below a tetrahedron: the target is not reached, the mesh stays
  // closed.
  const QuadricSimplifyResult tiny = simplify_quadric(sphere, {.target_faces = 1});
  EXPECT_FALSE(tiny.target_reached);
  EXPECT_GE(tiny.mesh.triangles.size(), 4u);
  EXPECT_TRUE(test::closed_and_oriented(tiny.mesh));
  EXPECT_GT(tiny.rejected, 0u);
}

TEST(SimplifyQuadric, OddInputIsHandled) {
  // A fin (three faces on one edge) and a repeated-corner face: the fin's edge is kept, the
  // degenerate face dropped, nothing throws.
  TriangleMesh m = test::square_grid_mesh(1.0f, 6);
  const auto fin_tip = static_cast<std::uint32_t>(m.vertices.size());
  m.vertices.emplace_back(0.0f, 0.0f, 1.0f);
  const Triangle first = m.triangles[30];
  m.triangles.push_back({first[0], first[1], fin_tip});
  m.triangles.push_back({first[0], first[0], first[2]});
  const QuadricSimplifyResult r = simplify_quadric(m, {.target_ratio = 0.3});
  bool fin_edge = false;
  for (const auto& [edge, uses] : test::edge_uses(r.mesh)) fin_edge = fin_edge || uses == 3;
  EXPECT_TRUE(fin_edge);
  for (const Triangle& t : r.mesh.triangles) EXPECT_TRUE(t[0] != t[1] && t[1] != t[2]);
}

TEST(SimplifyQuadric, BadInputIsOneInvalidArgument) {
  const TriangleMesh sphere = test::icosphere(1, 1.0f);
  TriangleMesh nan_vertex = sphere;
  nan_vertex.vertices[3].x() = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(simplify_quadric(nan_vertex), InvalidArgument);
  TriangleMesh out_of_range = sphere;
  out_of_range.triangles[2][1] = 9999;
  EXPECT_THROW(simplify_quadric(out_of_range), InvalidArgument);
  EXPECT_THROW(simplify_quadric(sphere, {.target_ratio = 0}), InvalidArgument);
  EXPECT_THROW(simplify_quadric(sphere, {.target_ratio = 1.5}), InvalidArgument);
  EXPECT_THROW(simplify_quadric(TriangleMesh{}), InvalidArgument);
  EXPECT_THROW(simplify_quadric(sphere, {.max_normal_change_deg = 0}), InvalidArgument);
  EXPECT_THROW(simplify_quadric(sphere, {.boundary_weight = -1}), InvalidArgument);
  try {
    simplify_quadric(sphere, {.target_ratio = 0});
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.option(), "target_ratio");
  }
}
