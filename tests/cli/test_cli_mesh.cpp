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

}  // namespace
}  // namespace cloudforge
