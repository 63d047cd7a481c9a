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

// `cloudforge compare MODEL TRUTH --poses POSES --true-poses TRUE_POSES --json`, parsed.
nlohmann::json compare_with_truth(const std::string& model, const std::string& truth,
                                  const std::string& poses, const std::string& true_poses) {
  const auto c = run_cli("compare " + model + " " + truth + " --poses " + poses + " --true-poses " +
                         true_poses + " --json");
  EXPECT_EQ(c.code, 0) << c.err;
  return c.code == 0 ? nlohmann::json::parse(c.out) : nlohmann::json::object();
}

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

  const nlohmann::json j = compare_with_truth(dir.file("model.ply"), dir.file("truth.ply"),
                                              dir.file("poses.json"), dir.file("true_poses.json"));
  ASSERT_TRUE(j.contains("poses"));
  // Reached on 2026-12-18: 0.0009 degree, 0.11 mm; Chamfer 2.9 mm, F-score 0.9985.
  EXPECT_EQ(j["poses"]["scans"].size(), 4u);
  EXPECT_LT(j["poses"]["max_rotation_deg"].get<double>(), 0.02);
  EXPECT_LT(j["poses"]["max_translation"].get<double>(), 0.002);
  EXPECT_LT(j["chamfer"].get<double>(), 0.005);
  EXPECT_GT(j["fscore"].get<double>(), 0.99);
  EXPECT_GT(j["normal_consistency"].get<double>(), 0.98);
}

// The pipeline the README gives for a user's own scans: three scans in their scanners' frames,
// with outliers, read from files (as a user's), to a coloured mesh and the poses.
TEST(CliScanToModel, YourOwnScansPipelineRegistersThreeScanFiles) {
  test::TempDir dir;
  const std::string cd = "cd " + std::string(CLOUDFORGE_FIXTURES_DIR) + "/../.. && ";
  std::string scans = "[";
  for (int v = 0; v < 3; ++v) {
    scans += std::string(v ? "," : "") + R"({"type": "synth.range_scan", "view": )" +
             std::to_string(v) + R"(, "views": 4, "frame": "scanner", "normals": false, "seed": )" +
             std::to_string(v + 1) + R"(, "noise": 0.003, "outliers": 0.01}, )" +
             R"({"type": "writers.pcd", "filename": ")" +
             dir.file("s" + std::to_string(v) + ".pcd") + "\"}";
  }
  scans += R"(, {"type": "synth.scene_truth", "tag": "truth", "views": 4, "poses_out": ")" +
           dir.file("true_poses.json") +
           R"("}, {"type": "writers.ply", "inputs": "truth", "filename": ")" +
           dir.file("truth.ply") + "\"}]";
  test::write_bytes(dir.file("scans.json"), scans);
  auto r = run_cli("run " + dir.file("scans.json") + " -q");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string vars = " --var a=" + dir.file("s0.pcd") + " --var b=" + dir.file("s1.pcd") +
                           " --var c=" + dir.file("s2.pcd") + " --var out=" + dir.file("model");
  r = run_cli("run pipelines/scans_to_model.json" + vars +
                  " --mkdir -q --set registered.voxel_size=0.02 --set poisson.depth=8",
              cd);
  ASSERT_EQ(r.code, 0) << r.err;
  const TriangleMesh model = read_mesh(dir.file("model/model.ply"));
  EXPECT_GT(model.triangles.size(), 50000u);
  EXPECT_EQ(model.vertex_colors.size(), model.vertices.size());
  // Three of the four true poses: paired by name ("scan 0" ... "scan 2").
  const nlohmann::json j =
      compare_with_truth(dir.file("model/model.ply"), dir.file("truth.ply"),
                         dir.file("model/poses.json"), dir.file("true_poses.json"));
  ASSERT_TRUE(j.contains("poses"));
  EXPECT_EQ(j["poses"]["scans"].size(), 3u);
  EXPECT_LT(j["poses"]["max_translation"].get<double>(), 0.002);
  EXPECT_LT(j["poses"]["max_rotation_deg"].get<double>(), 0.02);
  // Three scans see less than four do: the truth's far corners count against recall.
  EXPECT_GT(j["precision"].get<double>(), 0.99);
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
