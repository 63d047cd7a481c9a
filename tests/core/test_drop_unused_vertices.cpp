// drop_unused_vertices: unused vertices go with every per-vertex array, faces keep their corners'
// positions, and the returned map lets callers compact arrays of their own.
#include <cstdint>
#include <limits>

#include <gtest/gtest.h>

#include "cloudforge/core/triangle_mesh.hpp"

namespace cloudforge {
namespace {

TEST(DropUnusedVertices, KeepsUsedVerticesWithTheirAttributesAndRenumbersFaces) {
  TriangleMesh m;
  m.vertices = {{0, 0, 0}, {9, 9, 9}, {1, 0, 0}, {0, 1, 0}, {8, 8, 8}};
  m.vertex_normals = {{0, 0, 1}, {1, 0, 0}, {0, 0, 2}, {0, 0, 3}, {0, 1, 0}};
  m.vertex_colors = {{1, 1, 1}, {2, 2, 2}, {3, 3, 3}, {4, 4, 4}, {5, 5, 5}};
  Attribute& a = m.vertex_extra.add("id", ScalarType::Float32, 1, 5);
  for (std::size_t i = 0; i < 5; ++i) a.set(i, 0, double(i));
  m.triangles = {{3, 0, 2}};
  const std::vector<std::uint32_t> index = drop_unused_vertices(m);
  constexpr std::uint32_t kDropped = std::numeric_limits<std::uint32_t>::max();
  EXPECT_EQ(index, (std::vector<std::uint32_t>{0, kDropped, 1, 2, kDropped}));
  ASSERT_EQ(m.vertices.size(), 3u);
  EXPECT_EQ(m.vertices[m.triangles[0][0]], Eigen::Vector3f(0, 1, 0));
  EXPECT_EQ(m.vertices[m.triangles[0][2]], Eigen::Vector3f(1, 0, 0));
  EXPECT_EQ(m.vertex_normals[1], Eigen::Vector3f(0, 0, 2));
  EXPECT_EQ(m.vertex_colors[2].r, 4);
  const Attribute* id = m.vertex_extra.find("id");
  ASSERT_NE(id, nullptr);
  EXPECT_EQ(id->element_count(), 3u);
  EXPECT_EQ(id->get(2), 3.0);
  m.validate();
}

TEST(DropUnusedVertices, AllUsedIsTheIdentity) {
  TriangleMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  m.triangles = {{0, 1, 2}};
  EXPECT_EQ(drop_unused_vertices(m), (std::vector<std::uint32_t>{0, 1, 2}));
  EXPECT_EQ(m.vertices.size(), 3u);
}

}  // namespace
}  // namespace cloudforge
