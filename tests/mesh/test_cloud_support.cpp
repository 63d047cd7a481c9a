// A reconstructed mesh against the cloud it came from: colours carried over, invented surface
// (faces far from every point) trimmed away.
#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/mesh/color_transfer.hpp"
#include "cloudforge/mesh/trim_to_points.hpp"
#include "support/meshes.hpp"

using namespace cloudforge;

namespace {

// Points over the square z = 0, |x|, |y| <= half, every `step` metres: red where x < 0, blue
// elsewhere.
PointCloud two_colour_square(float half, float step) {
  PointCloud c;
  for (float x = -half; x <= half + 1e-6f; x += step) {
    for (float y = -half; y <= half + 1e-6f; y += step) {
      c.points.emplace_back(x, y, 0.0f);
      c.colors.push_back(x < 0 ? Rgb8{255, 0, 0} : Rgb8{0, 0, 255});
    }
  }
  return c;
}

}  // namespace

TEST(ColorTransfer, VerticesTakeTheirSideColour) {
  TriangleMesh mesh = test::square_grid_mesh(1.0f, 20);
  const PointCloud cloud = two_colour_square(1.0f, 0.01f);
  const ColorTransferResult r = transfer_vertex_colors(mesh, cloud, {.k = 4});
  EXPECT_EQ(r.colored, mesh.vertices.size());
  ASSERT_EQ(mesh.vertex_colors.size(), mesh.vertices.size());
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
    const float x = mesh.vertices[v].x();
    if (std::abs(x) < 0.02f) continue;  // on the seam the blend is right too
    EXPECT_EQ(mesh.vertex_colors[v], x < 0 ? (Rgb8{255, 0, 0}) : (Rgb8{0, 0, 255})) << v;
  }
}

TEST(ColorTransfer, FarVerticesKeepTheFallbackAndBadInputIsRefused) {
  TriangleMesh mesh = test::square_grid_mesh(1.0f, 10);
  const PointCloud half = two_colour_square(0.5f, 0.01f);
  const ColorTransferResult r = transfer_vertex_colors(mesh, half, {.max_distance = 0.1});
  EXPECT_GT(r.too_far, 0u);
  EXPECT_EQ(r.colored + r.too_far, mesh.vertices.size());
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
    const bool far =
        std::max(std::abs(mesh.vertices[v].x()), std::abs(mesh.vertices[v].y())) > 0.65f;
    if (far) {
      EXPECT_EQ(mesh.vertex_colors[v], (Rgb8{128, 128, 128})) << v;
    }
  }
  PointCloud grey = half;
  grey.colors.clear();
  EXPECT_THROW(transfer_vertex_colors(mesh, grey), InvalidArgument);
  EXPECT_THROW(transfer_vertex_colors(mesh, half, {.k = 0}), InvalidArgument);
  EXPECT_THROW(transfer_vertex_colors(mesh, PointCloud{}), InvalidArgument);
}

TEST(TrimToPoints, FacesBeyondTheDataGoAndTheRestStays) {
  // A 2 m square mesh over data covering only its middle metre.
  const TriangleMesh mesh = test::square_grid_mesh(1.0f, 20);
  const PointCloud middle = two_colour_square(0.5f, 0.02f);
  const TrimToPointsResult r = trim_to_points(mesh, middle, {.max_distance = 0.03});
  ASSERT_FALSE(r.mesh.triangles.empty());
  EXPECT_EQ(r.removed_faces + r.mesh.triangles.size(), mesh.triangles.size());
  for (const auto& v : r.mesh.vertices) {
    EXPECT_LE(std::max(std::abs(v.x()), std::abs(v.y())), 0.53f);
  }
  // The middle square's 10 x 10 cells (0.1 m each) are all kept: 200 triangles.
  EXPECT_EQ(r.mesh.triangles.size(), 200u);
  // One near corner is enough to keep the ring of faces around it.
  EXPECT_GT(trim_to_points(mesh, middle, {.max_distance = 0.03, .min_near_corners = 1})
                .mesh.triangles.size(),
            200u);
  EXPECT_THROW(trim_to_points(mesh, middle, {.max_distance = 0.0}), InvalidArgument);
  EXPECT_THROW(trim_to_points(mesh, middle, {.max_distance = 0.1, .min_near_corners = 4}),
               InvalidArgument);
  EXPECT_THROW(trim_to_points(mesh, PointCloud{}, {.max_distance = 0.1}), InvalidArgument);
}
