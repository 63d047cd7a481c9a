// `cloudforge compare` as a user runs it: a cloud against a mesh in JSON, the distance field
// written for the viewer, an output that would replace an input refused before any work.
#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/cli_runner.hpp"
#include "cloudforge/io/io.hpp"
#include "cloudforge/synth/mesh_sampling.hpp"
#include "support/meshes.hpp"
#include "support/test_support.hpp"

namespace cloudforge {
namespace {

using test::run_cli;

TEST(CliCompare, ACloudAgainstAMeshInJsonAndTheDistanceField) {
  test::TempDir dir;
  const TriangleMesh cube = test::box_mesh({0, 0, 0}, {1, 1, 1});
  write_mesh(dir.file("cube.ply"), cube);
  PointCloud near = sample_mesh_surface(cube, 5000, 3);
  for (std::size_t i = 0; i < near.size(); ++i) near.points[i] += 0.01f * near.normals[i];
  write_point_cloud(dir.file("near.pcd"), near);
  const auto r =
      run_cli("compare " + dir.file("near.pcd") + " " + dir.file("cube.ply") +
              " --json --samples 5000 --threshold 0.02 --distance-out " + dir.file("d.ply"));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["a_to_b"]["mean"].get<double>(), 0.01, 1e-5);
  EXPECT_EQ(j["b_to_a"]["points"].get<std::size_t>(), 5000u);
  EXPECT_TRUE(j["b_to_a"]["sampled"].get<bool>());
  EXPECT_DOUBLE_EQ(j["precision"].get<double>(), 1.0);
  const PointCloud d = read_point_cloud(dir.file("d.ply"));
  const Attribute* field = d.extra.find("distance");
  ASSERT_NE(field, nullptr);
  ASSERT_EQ(field->element_count(), near.size());
  EXPECT_NEAR(field->get(17), 0.01, 1e-5);
  // The text report names both sides.
  const auto text = run_cli("compare " + dir.file("cube.ply") + " " + dir.file("near.pcd"));
  ASSERT_EQ(text.code, 0) << text.err;
  EXPECT_NE(text.out.find("mesh, 12 triangles"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("F-score"), std::string::npos) << text.out;
}

TEST(CliCompare, AnOutputThatWouldReplaceAnInputIsRefused) {
  test::TempDir dir;
  write_mesh(dir.file("cube.ply"), test::box_mesh({0, 0, 0}, {1, 1, 1}));
  const auto r = run_cli("compare " + dir.file("cube.ply") + " " + dir.file("cube.ply") +
                         " --distance-out " + dir.file("cube.ply"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--distance-out"), std::string::npos) << r.err;
  const auto missing = run_cli("compare " + dir.file("nope.ply") + " " + dir.file("cube.ply"));
  EXPECT_EQ(missing.code, 1);
  EXPECT_NE(missing.err.find("nope.ply"), std::string::npos) << missing.err;
}

}  // namespace
}  // namespace cloudforge
