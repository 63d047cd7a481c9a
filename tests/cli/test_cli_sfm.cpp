// `cloudforge sample --photos`, `sfm` and `sfm-compare` as a user runs them: built-in photographs
// to a COLMAP text model whose cameras match the written truth; bad folders are one clear error.
#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/cli_runner.hpp"
#include "support/test_support.hpp"

namespace cloudforge {
namespace {

namespace fs = std::filesystem;
using test::run_cli;

TEST(CliSfm, PhotographsOfTheBuiltInSceneBecomeAModelNearTheTruth) {
  test::TempDir dir;
  const std::string photos = dir.file("photos"), model = dir.file("model");
  ASSERT_EQ(run_cli("-q sample " + photos + " --photos --views 5").code, 0);
  EXPECT_TRUE(fs::exists(fs::path(photos) / "K.txt"));
  EXPECT_TRUE(fs::exists(fs::path(photos) / "gt_cameras" / "view_04.png.camera"));
  const auto sfm = run_cli("sfm " + photos + " " + model + " --single-camera");
  ASSERT_EQ(sfm.code, 0) << sfm.err;
  EXPECT_NE(sfm.out.find("5 of 5 images registered"), std::string::npos) << sfm.out;
  for (const char* f :
       {"cameras.txt", "images.txt", "points3D.txt", "points.ply", "cameras.ply", "report.json"}) {
    EXPECT_TRUE(fs::exists(fs::path(model) / f)) << f;
  }
  const auto compare = run_cli("sfm-compare " + model + " " + photos + "/gt_cameras --json");
  ASSERT_EQ(compare.code, 0) << compare.err;
  const auto j = nlohmann::json::parse(compare.out);
  EXPECT_EQ(j["registered"], 5);
  EXPECT_LT(j["max_centre_error"].get<double>(), 0.05);
  EXPECT_LT(j["max_rotation_error_deg"].get<double>(), 0.3);
  // A model compared with itself (a COLMAP text model as the truth) is exact.
  const auto self = run_cli("sfm-compare " + model + " " + model + " --json");
  ASSERT_EQ(self.code, 0) << self.err;
  EXPECT_LT(nlohmann::json::parse(self.out)["max_centre_error"].get<double>(), 1e-9);
}

TEST(CliSfm, RefusesFoldersWithoutPhotographsByName) {
  test::TempDir dir;
  fs::create_directories(dir.path() / "empty");
  test::write_bytes(dir.file("empty/readme.txt"), "no photographs\n");
  const auto none = run_cli("sfm " + dir.file("empty") + " " + dir.file("out"));
  EXPECT_EQ(none.code, 1);
  EXPECT_NE(none.err.find("empty"), std::string::npos) << none.err;
  EXPECT_FALSE(fs::exists(dir.path() / "out" / "cameras.txt"));
  const auto missing = run_cli("sfm " + dir.file("nowhere") + " " + dir.file("out"));
  EXPECT_EQ(missing.code, 2);
  const auto bad_truth = run_cli("sfm-compare " + dir.file("empty") + " " + dir.file("empty"));
  EXPECT_EQ(bad_truth.code, 1);
  EXPECT_NE(bad_truth.err.find("cameras.txt"), std::string::npos) << bad_truth.err;
}

}  // namespace
}  // namespace cloudforge
