// Small-hole filling on shapes with known holes: a sphere with faces cut out closes again with
// its area, an open grid keeps its outer border, and bad input is one clear error.
#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/mesh/fill_holes.hpp"
#include "mesh/mesh_checks.hpp"
#include "support/meshes.hpp"

namespace cloudforge {
namespace {

// `mesh` without the faces in [first, first + count) and the face `other`.
TriangleMesh with_holes(const TriangleMesh& mesh, std::size_t first, std::size_t count,
                        std::size_t other) {
  TriangleMesh out = mesh;
  out.triangles.clear();
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    if ((f < first || f >= first + count) && f != other) out.triangles.push_back(mesh.triangles[f]);
  }
  return out;
}

TEST(FillHoles, ASphereWithHolesClosesAgainWithItsArea) {
  const TriangleMesh sphere = test::icosphere(3, 1.0f);  // 1280 faces
  const TriangleMesh holed = with_holes(sphere, 100, 4, 900);
  ASSERT_FALSE(test::closed_and_oriented(holed));
  const FillHolesResult r = fill_small_holes(holed);
  EXPECT_TRUE(test::closed_and_oriented(r.mesh));
  EXPECT_GE(r.filled, 2u);
  EXPECT_EQ(r.left_open, 0u);
  EXPECT_EQ(r.mesh.triangles.size(), holed.triangles.size() + r.faces_added);
  EXPECT_EQ(r.mesh.vertices.size(), sphere.vertices.size());  // no new vertices
  EXPECT_NEAR(test::surface_area(r.mesh), test::surface_area(sphere),
              0.002 * test::surface_area(sphere));
  // Only the holes changed: every original face is still there, first and in order.
  for (std::size_t f = 0; f < holed.triangles.size(); ++f) {
    ASSERT_EQ(r.mesh.triangles[f], holed.triangles[f]);
  }
}

TEST(FillHoles, ALoopLongerThanTheLimitStaysOpen) {
  const TriangleMesh grid = test::square_grid_mesh(1.0f, 8);  // border of 32 edges
  const FillHolesResult big = fill_small_holes(grid, {.max_edges = 20});
  EXPECT_EQ(big.filled, 0u);
  EXPECT_EQ(big.left_open, 1u);
  EXPECT_EQ(big.mesh.triangles, grid.triangles);
  // With a larger limit the border is a hole like any other, closed on the back of the sheet
  // by ears whose new edges the grid does not already have.
  const FillHolesResult all = fill_small_holes(grid, {.max_edges = 40});
  EXPECT_EQ(all.filled + all.left_open, 1u);
  for (const auto& [edge, uses] : test::edge_uses(all.mesh)) ASSERT_LE(uses, 2);
  if (all.filled == 1) {
    EXPECT_TRUE(test::closed_and_oriented(all.mesh));
  }
}

TEST(FillHoles, BadInputIsOneClearError) {
  const TriangleMesh sphere = test::icosphere(1, 1.0f);
  EXPECT_THROW(fill_small_holes(sphere, {.max_edges = 2}), InvalidArgument);
  TriangleMesh bad = sphere;
  bad.triangles[0][1] = 100000;
  EXPECT_THROW(fill_small_holes(bad), InvalidArgument);
  // A closed mesh has nothing to fill.
  const FillHolesResult none = fill_small_holes(sphere);
  EXPECT_EQ(none.filled + none.left_open, 0u);
  EXPECT_EQ(none.mesh.triangles, sphere.triangles);
}

}  // namespace
}  // namespace cloudforge
