// `cloudforge register` and `merge` as a user runs them: real scans without a guess, a guess
// file, untrusted results refused (nothing written) unless --accept-weak, outputs that would
// replace inputs refused before any work, and registration.apply in a pipeline.
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "cli/cli_runner.hpp"
#include "cloudforge/io/io.hpp"
#include "cloudforge/io/poses.hpp"
#include "support/shapes.hpp"
#include "support/test_support.hpp"

namespace cloudforge {
namespace {

using test::run_cli;

void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
}

TEST(CliRegister, RealScansWithoutAGuessAreAlignedAndTheTransformWritten) {
  CLOUDFORGE_REQUIRE_DATA(bun0, "clouds/bun0.pcd");
  CLOUDFORGE_REQUIRE_DATA(bun4, "clouds/bun4.pcd");
  test::TempDir dir;
  const auto r =
      run_cli("register " + bun0 + " " + bun4 + " -o " + dir.file("a.pcd") + " --transform-out " +
              dir.file("t.txt") + " --events " + dir.file("e.jsonl"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("trusted"), std::string::npos) << r.out;
  const std::vector<ScanPose> t = read_pose_text(dir.file("t.txt"));
  ASSERT_EQ(t.size(), 1u);
  EXPECT_NEAR(Eigen::AngleAxisd(t[0].pose.linear()).angle() * 180 / M_PI, 34.4, 1.0);
  EXPECT_EQ(read_point_cloud(dir.file("a.pcd")).size(), read_point_cloud(bun0).size());
  std::ifstream events(dir.file("e.jsonl"));
  std::string line, last;
  while (std::getline(events, line)) last = line;
  EXPECT_NE(last.find("\"status\":\"ok\""), std::string::npos) << last;
}

TEST(CliRegister, AGuessThatIsNotRigidIsOneErrorWithItsLine) {
  CLOUDFORGE_REQUIRE_DATA(bun0, "clouds/bun0.pcd");
  test::TempDir dir;
  write_text(dir.file("g.txt"), "2 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
  const auto r = run_cli("register " + bun0 + " " + bun0 + " --init " + dir.file("g.txt"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("g.txt:"), std::string::npos) << r.err;
}

TEST(CliRegister, AnUntrustedResultWritesNothingUnlessAcceptWeak) {
  test::TempDir dir;
  const PointCloud plane = test::plane_grid({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 40, 40, 0.02f, 0.02f);
  write_point_cloud(dir.file("p.pcd"), plane);
  const std::string args = "register " + dir.file("p.pcd") + " " + dir.file("p.pcd") + " -o " +
                           dir.file("out.pcd") + " --init " + dir.file("i.txt");
  write_text(dir.file("i.txt"), "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
  const auto refused = run_cli(args);
  EXPECT_EQ(refused.code, 1);
  EXPECT_NE(refused.err.find("unconstrained"), std::string::npos) << refused.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("out.pcd")));
  const auto kept = run_cli(args + " --accept-weak");
  EXPECT_EQ(kept.code, 0);
  EXPECT_TRUE(std::filesystem::exists(dir.file("out.pcd")));
  // The untrusted first result started a rotation search, which found nothing better.
  EXPECT_NE(kept.out.find("rotation search: 24 starts; none was trusted"), std::string::npos)
      << kept.out;
  const auto plain = run_cli(args + " --accept-weak --no-rotation-search");
  EXPECT_EQ(plain.code, 0);
  EXPECT_EQ(plain.out.find("rotation search"), std::string::npos) << plain.out;
}

TEST(CliRegister, AnOutputThatWouldReplaceAnInputIsRefusedFirst) {
  test::TempDir dir;
  write_point_cloud(dir.file("a.pcd"), test::bumpy_sphere(500, 1));
  const std::string before = test::read_bytes(dir.file("a.pcd"));
  const auto r = run_cli("register " + dir.file("a.pcd") + " " + dir.file("a.pcd") + " --events " +
                         dir.file("a.pcd"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("would replace the input"), std::string::npos) << r.err;
  EXPECT_EQ(test::read_bytes(dir.file("a.pcd")), before);
}

TEST(CliMerge, PiecesOfOneScanMergeIntoOneModelWithScanIndices) {
  CLOUDFORGE_REQUIRE_DATA(a, "clouds/bun01.pcd");
  CLOUDFORGE_REQUIRE_DATA(b, "clouds/bun02.pcd");
  CLOUDFORGE_REQUIRE_DATA(c, "clouds/bun03.pcd");
  test::TempDir dir;
  // bun01..03 are parts of bun0, in its frame: roughly aligned already.
  const auto r = run_cli("merge " + a + " " + b + " " + c + " --rough -o " + dir.file("m.ply") +
                         " --poses-out " + dir.file("p.json"));
  ASSERT_EQ(r.code, 0) << r.err;
  const PointCloud m = read_point_cloud(dir.file("m.ply"));
  EXPECT_TRUE(m.extra.contains("scan"));
  // The truth is the identity; 200-point pieces that touch only along their borders (6 mm
  // spacing) leave ICP a few degrees of slide.
  for (const ScanPose& p : read_pose_json(dir.file("p.json"))) {
    EXPECT_LT(Eigen::AngleAxisd(p.pose.linear()).angle() * 180 / M_PI, 5.0) << p.scan;
    EXPECT_LT(p.pose.translation().norm(), 0.01) << p.scan;
  }
}

TEST(CliRun, RegistrationApplyMovesACloudByANamedPose) {
  test::TempDir dir;
  write_point_cloud(dir.file("in.pcd"), test::bumpy_sphere(300, 2));
  write_text(dir.file("p.txt"), "scan first\n1 0 0 5\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
  write_text(dir.file("p.json"),
             "[\"" + dir.file("in.pcd") + "\", {\"type\": \"registration.apply\", \"poses\": \"" +
                 dir.file("p.txt") + "\", \"scan\": \"first\"}, \"" + dir.file("out.pcd") + "\"]");
  const auto r = run_cli("run " + dir.file("p.json"));
  ASSERT_EQ(r.code, 0) << r.err;
  const PointCloud in = read_point_cloud(dir.file("in.pcd"));
  const PointCloud out = read_point_cloud(dir.file("out.pcd"));
  ASSERT_EQ(in.size(), out.size());
  EXPECT_FLOAT_EQ(out.points[0].x(), in.points[0].x() + 5);
}

}  // namespace
}  // namespace cloudforge
