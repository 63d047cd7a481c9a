// Connected components of a mesh made of known parts, and removing the small ones.
#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/mesh/components.hpp"
#include "mesh/mesh_checks.hpp"
#include "support/meshes.hpp"

using namespace cloudforge;

namespace {

void append(TriangleMesh& into, const TriangleMesh& part, const Eigen::Vector3f& offset) {
  const auto base = static_cast<std::uint32_t>(into.vertices.size());
  for (const auto& v : part.vertices) into.vertices.push_back(v + offset);
  for (const Triangle& t : part.triangles)
    into.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
}

// A sphere (320 faces, radius 1), a unit box (12 faces, area 6) and one right triangle (area 2),
// far apart.
TriangleMesh three_parts() {
  TriangleMesh m;
  append(m, test::icosphere(2, 1.0f), {0, 0, 0});
  append(m, test::box_mesh({0, 0, 0}, {1, 1, 1}), {5, 0, 0});
  TriangleMesh triangle;
  triangle.vertices = {{0, 0, 0}, {2, 0, 0}, {0, 2, 0}};
  triangle.triangles = {{0, 1, 2}};
  append(m, triangle, {0, 5, 0});
  return m;
}

}  // namespace

TEST(MeshComponents, CountsSizesAndAreas) {
  const TriangleMesh m = three_parts();
  const MeshComponents c = connected_components(m);
  ASSERT_EQ(c.count(), 3u);
  EXPECT_EQ(c.face_counts, (std::vector<std::size_t>{320, 12, 1}));
  EXPECT_NEAR(c.areas[1], 6.0, 1e-9);
  EXPECT_NEAR(c.areas[2], 2.0, 1e-9);
  EXPECT_NEAR(c.areas[0], test::surface_area(test::icosphere(2, 1.0f)), 1e-6);
  EXPECT_EQ(c.face_labels[0], 0u);
  EXPECT_EQ(c.face_labels[320], 1u);
  EXPECT_EQ(c.face_labels[332], 2u);
}

TEST(MeshComponents, ASharedVertexDoesNotJoin) {
  TriangleMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}};
  m.triangles = {{0, 1, 2}, {0, 3, 4}};
  EXPECT_EQ(connected_components(m).count(), 2u);
  m.triangles.push_back({0, 2, 3});  // joins both through edges 0-2 and 0-3
  EXPECT_EQ(connected_components(m).count(), 1u);
}

TEST(MeshComponents, RemovesSmallOnes) {
  const TriangleMesh m = three_parts();
  const RemoveComponentsResult by_faces = remove_small_components(m, {.min_faces = 12});
  EXPECT_EQ(by_faces.components_removed, 1u);
  EXPECT_EQ(by_faces.faces_removed, 1u);
  EXPECT_EQ(by_faces.mesh.triangles.size(), 332u);
  const RemoveComponentsResult by_share = remove_small_components(m, {.min_area_fraction = 0.5});
  EXPECT_EQ(by_share.components_kept, 1u);
  EXPECT_EQ(by_share.mesh.triangles.size(), 320u);
  EXPECT_EQ(by_share.mesh.vertices.size(), test::icosphere(2, 1.0f).vertices.size());
  const RemoveComponentsResult by_area = remove_small_components(m, {.min_area = 3});
  EXPECT_EQ(by_area.mesh.triangles.size(), 332u);
  EXPECT_TRUE(test::closed_and_oriented(by_area.mesh));
  EXPECT_THROW(remove_small_components(m, {.min_area = -1}), InvalidArgument);
  EXPECT_THROW(remove_small_components(m, {.min_area_fraction = 2}), InvalidArgument);
}
