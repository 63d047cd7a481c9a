// `cloudforge mesh METHOD IN OUT` as a user runs it: ball pivoting from a PLY with normals to a
// mesh file, a cloud without normals refused with the stage that computes them, a missing file
// named as missing.
#include <gtest/gtest.h>

#include "cli/cli_runner.hpp"
#include "cloudforge/io/io.hpp"
#include "cloudforge/synth/mesh_sampling.hpp"
#include "support/meshes.hpp"
#include "support/test_support.hpp"

namespace cloudforge {
namespace {

using test::run_cli;

TEST(CliMesh, BallPivotingMakesAMeshFileFromOrientedPoints) {
  test::TempDir dir;
  PointCloud c = sample_mesh_surface(test::icosphere(5, 1.0f), 3000, 2);
  for (std::size_t i = 0; i < c.size(); ++i) c.normals[i] = c.points[i].normalized();
  c.extra.clear();
  write_point_cloud(dir.file("in.ply"), c);
  const auto r = run_cli("mesh ball_pivoting " + dir.file("in.ply") + " " + dir.file("out.ply"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("surface.ball_pivoting"), std::string::npos) << r.out;
  const TriangleMesh m = read_mesh(dir.file("out.ply"));
  EXPECT_EQ(m.vertices.size(), c.size());
  EXPECT_GT(m.triangles.size(), 5900u);  // a closed sphere of 3000 points has 5996
  c.normals.clear();
  write_point_cloud(dir.file("bare.ply"), c);
  const auto bare = run_cli("mesh ball-pivoting " + dir.file("bare.ply") + " " + dir.file("b.ply"));
  EXPECT_EQ(bare.code, 1);
  EXPECT_NE(bare.err.find("features.normals"), std::string::npos) << bare.err;
}

TEST(CliMesh, AMissingInputIsNamedAsMissingNotAsACloudWithoutFaces) {
  test::TempDir dir;
  const auto r =
      run_cli("mesh simplify_quadric " + dir.file("absent.ply") + " " + dir.file("o.ply"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("absent.ply: no such file"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("holds no faces"), std::string::npos) << r.err;
}

// The shipped adaptive meshing pipeline on a 5 cm sphere (its cell sizes suit scans of a few
// decimetres): a closed-looking surface of the sphere's area, at most 200k faces.
TEST(CliMesh, TheAdaptiveMeshPipelineMeshesASphere) {
  test::TempDir dir;
  TriangleMesh sphere = test::icosphere(6, 0.05f);
  PointCloud c = sample_mesh_surface(sphere, 200000, 3);
  for (std::size_t i = 0; i < c.size(); ++i) c.normals[i] = c.points[i].normalized();
  c.extra.clear();
  write_point_cloud(dir.file("in.ply"), c);
  const auto r = run_cli("run pipelines/adaptive_mesh.json --input " + dir.file("in.ply") +
                             " --output " + dir.file("out.ply") + " -q",
                         "cd " + std::string(CLOUDFORGE_FIXTURES_DIR) + "/../.. && ");
  ASSERT_EQ(r.code, 0) << r.err;
  const TriangleMesh m = read_mesh(dir.file("out.ply"));
  EXPECT_LE(m.triangles.size(), 200000u);
  EXPECT_LT(m.vertices.size(), c.size() / 2);  // the octree kept fewer points than the scan
  double area = 0;
  for (const Triangle& t : m.triangles) {
    const Eigen::Vector3d a = m.vertices[t[0]].cast<double>(), b = m.vertices[t[1]].cast<double>(),
                          d = m.vertices[t[2]].cast<double>();
    area += (b - a).cross(d - a).norm() / 2;
  }
  EXPECT_NEAR(area, 4 * M_PI * 0.05 * 0.05, 0.03 * 4 * M_PI * 0.05 * 0.05);
}

}  // namespace
}  // namespace cloudforge
