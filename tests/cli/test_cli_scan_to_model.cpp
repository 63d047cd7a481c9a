// The README's main job: pipelines/scan_to_model.json from scans with unknown poses to a
// coloured mesh, measured against the scene's true surface and poses (accuracy, not timing).
#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/cli_runner.hpp"
#include "cloudforge/io/io.hpp"
#include "support/test_support.hpp"

namespace cloudforge {
namespace {

using test::run_cli;

TEST(CliScanToModel, ShippedPipelineRecoversThePosesAndTheSurface) {
  test::TempDir dir;
  const std::string out = dir.path().string();
  const auto r = run_cli("run pipelines/scan_to_model.json --var out=" + out + " -q",
                         "cd " + std::string(CLOUDFORGE_FIXTURES_DIR) + "/../.. && ");
  ASSERT_EQ(r.code, 0) << r.err;
  const TriangleMesh model = read_mesh(dir.file("model.ply"));
  EXPECT_EQ(model.triangles.size(), 60000u);
  EXPECT_EQ(model.vertex_colors.size(), model.vertices.size());
  EXPECT_EQ(read_mesh(dir.file("model.glb")).triangles.size(), model.triangles.size());

  const auto c =
      run_cli("compare " + dir.file("model.ply") + " " + dir.file("truth.ply") + " --poses " +
              dir.file("poses.json") + " --true-poses " + dir.file("true_poses.json") + " --json");
  ASSERT_EQ(c.code, 0) << c.err;
  const nlohmann::json j = nlohmann::json::parse(c.out);
  // Reached on 2026-12-18: 0.0009 degree, 0.11 mm; Chamfer 2.9 mm, F-score 0.9985.
  EXPECT_EQ(j["poses"]["scans"].size(), 4u);
  EXPECT_LT(j["poses"]["max_rotation_deg"].get<double>(), 0.02);
  EXPECT_LT(j["poses"]["max_translation"].get<double>(), 0.002);
  EXPECT_LT(j["chamfer"].get<double>(), 0.005);
  EXPECT_GT(j["fscore"].get<double>(), 0.99);
  EXPECT_GT(j["normal_consistency"].get<double>(), 0.98);
}

// Poses without their truth, or lists that cannot be paired, are usage errors.
TEST(CliScanToModel, ComparePosesNeedBothListsThatPair) {
  test::TempDir dir;
  test::write_bytes(dir.file("a.xyz"), "0 0 0\n1 0 0\n0 1 0\n");
  test::write_bytes(dir.file("one.txt"), "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
  test::write_bytes(dir.file("two.txt"),
                    "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n1 0 0 1\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
  auto r = run_cli("compare " + dir.file("a.xyz") + " " + dir.file("a.xyz") + " --poses " +
                   dir.file("one.txt"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("go together"), std::string::npos) << r.err;
  r = run_cli("compare " + dir.file("a.xyz") + " " + dir.file("a.xyz") + " --poses " +
              dir.file("one.txt") + " --true-poses " + dir.file("two.txt"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("do not pair"), std::string::npos) << r.err;
  // Paired in order, the same poses: no error.
  r = run_cli("compare " + dir.file("a.xyz") + " " + dir.file("a.xyz") + " --poses " +
              dir.file("two.txt") + " --true-poses " + dir.file("two.txt") + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_LT(nlohmann::json::parse(r.out)["poses"]["max_translation"].get<double>(), 1e-12);
}

}  // namespace
}  // namespace cloudforge
