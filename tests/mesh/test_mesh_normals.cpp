// Face normals, areas and vertex normals of shapes whose answers are exact.
#include <cmath>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/mesh/mesh_normals.hpp"
#include "support/meshes.hpp"

using namespace cloudforge;

TEST(MeshNormals, BoxFacesPointOutward) {
  const TriangleMesh box = test::box_mesh({-1, -2, -3}, {1, 2, 3});
  const auto normals = estimate_face_normals(box);
  const auto areas = face_areas(box);
  double total = 0;
  for (std::size_t f = 0; f < box.triangles.size(); ++f) {
    const Triangle& t = box.triangles[f];
    const Eigen::Vector3f centroid =
        (box.vertices[t[0]] + box.vertices[t[1]] + box.vertices[t[2]]) / 3;
    // The outward axis: the one on which the centroid touches the box.
    const Eigen::Vector3f scaled = centroid.cwiseQuotient(Eigen::Vector3f(1, 2, 3));
    Eigen::Index axis = 0;
    scaled.cwiseAbs().maxCoeff(&axis);
    Eigen::Vector3f expected = Eigen::Vector3f::Zero();
    expected[axis] = scaled[axis] > 0 ? 1.0f : -1.0f;
    EXPECT_TRUE(normals[f].isApprox(expected, 1e-6f)) << normals[f].transpose();
    total += areas[f];
  }
  EXPECT_NEAR(total, 2 * (2 * 4 + 2 * 6 + 4 * 6), 1e-9);
}

TEST(MeshNormals, SphereVertexNormalsAreRadial) {
  TriangleMesh sphere = test::icosphere(3, 2.0f);
  const auto& normals = add_vertex_normals(sphere);
  ASSERT_EQ(sphere.vertex_normals.size(), sphere.vertices.size());
  for (std::size_t v = 0; v < normals.size(); ++v) {
    EXPECT_GT(normals[v].dot(sphere.vertices[v].normalized()), 0.999f);
  }
}

TEST(MeshNormals, DegenerateFacesAndBadIndices) {
  TriangleMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  m.triangles = {{0, 1, 2}};
  EXPECT_TRUE(std::isnan(estimate_face_normals(m)[0].x()));
  EXPECT_EQ(face_areas(m)[0], 0.0);
  m.triangles[0][2] = 3;
  EXPECT_THROW(estimate_face_normals(m), InvalidArgument);
  EXPECT_THROW(add_vertex_normals(m), InvalidArgument);
}
