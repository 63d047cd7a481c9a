// The command-line tool end to end: output, exit codes (0 ok, 1 bad input, 2 usage), and that a
// failure never damages existing files.
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/cli_runner.hpp"
#include "cloudforge/io/pcd/pcd.hpp"
#include "support/test_support.hpp"

using namespace cloudforge;

namespace {

using Result = test::CliResult;
using test::run_cli;

std::size_t lines(const std::string& s) {
  std::size_t n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

}  // namespace

TEST(Cli, SampleThenInfoAsJson) {
  test::TempDir dir;
  Result r = run_cli("sample " + dir.path().string() + " --scans 2 --width 64 --height 48");
  ASSERT_EQ(r.code, 0) << r.err;
  r = run_cli("info --json " + dir.file("scan_00.pcd") + " " + dir.file("scan_01.ply"));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j.size(), 2u);
  EXPECT_EQ(j[0]["format"], "pcd");
  EXPECT_EQ(j[0]["encoding"], "binary_compressed");
  EXPECT_EQ(j[0]["points"], 64 * 48);
  EXPECT_EQ(j[0]["organized"], true);
  EXPECT_EQ(j[0]["finite"].get<std::size_t>() + j[0]["nan"].get<std::size_t>(), 64u * 48u);
  EXPECT_GT(j[0]["mean_spacing"].get<double>(), 0.0);
  EXPECT_EQ(j[1]["format"], "ply");
  EXPECT_EQ(j[1]["points"], 64 * 48);
}

TEST(Cli, InfoReportsMeshCounts) {
  CLOUDFORGE_REQUIRE_DATA(cube, "meshes/cube.ply");
  const Result r = run_cli("info --json " + cube);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j[0]["vertices"], 24);
  EXPECT_EQ(j[0]["triangles"], 12);
}

TEST(Cli, ConvertRoundTripKeepsEveryAttribute) {
  test::TempDir dir;
  ASSERT_EQ(run_cli("sample " + dir.path().string() + " --scans 1 --width 40 --height 30").code, 0);
  const std::string pcd = dir.file("scan_00.pcd");
  for (const std::string flags : {"--ascii", "--binary", "--big-endian"}) {
    SCOPED_TRACE(flags);
    ASSERT_EQ(run_cli("convert " + pcd + " " + dir.file("a.ply") + " " + flags).code, 0);
    ASSERT_EQ(
        run_cli("convert " + dir.file("a.ply") + " " + dir.file("b.pcd") + " --compressed").code,
        0);
    PointCloud original = read_pcd(pcd);
    PointCloud back = read_pcd(dir.file("b.pcd"));
    // PLY has no organized layout or viewpoint; everything else must survive.
    EXPECT_EQ(back.size(), original.size());
    original.set_unorganized();
    original.sensor_pose = back.sensor_pose;
    EXPECT_TRUE(back.identical_to(original));
  }
}

TEST(Cli, BadInputGivesOneLineAndExitOne) {
  test::TempDir dir;
  const std::string bad = dir.file("bad.pcd");
  test::write_bytes(bad,
                    "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 10\nHEIGHT 1\n"
                    "POINTS 10\nDATA binary\n1234");
  Result r = run_cli("info " + bad);
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(lines(r.err), 1u) << r.err;
  EXPECT_EQ(r.err.rfind("cloudforge: error: " + bad + ": byte ", 0), 0u) << r.err;

  r = run_cli("info " + dir.file("missing.pcd"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("missing.pcd: no such file"), std::string::npos) << r.err;

  r = run_cli("info " + dir.file("scan.las"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("unknown file extension '.las'"), std::string::npos) << r.err;
}

TEST(Cli, FailedConvertLeavesTheExistingTargetAlone) {
  test::TempDir dir;
  const std::string bad = dir.file("bad.pcd"), target = dir.file("keep.ply");
  test::write_bytes(bad, "VERSION 0.7\nFIELDS x y z\nDATA ascii\n");
  test::write_bytes(target, "precious");
  const Result r = run_cli("convert " + bad + " " + target);
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(test::read_bytes(target), "precious");
}

TEST(Cli, UsageErrorsExitTwo) {
  EXPECT_EQ(run_cli("info").code, 2);
  EXPECT_EQ(run_cli("frobnicate").code, 2);
  EXPECT_EQ(run_cli("convert a.pcd b.ply --ascii --compressed").code, 2);
  EXPECT_EQ(run_cli("--threads -3 info x.pcd").code, 2);
}

TEST(Cli, HelpOnEverySubcommandShowsDefaults) {
  for (const std::string sub : {"info", "convert", "sample"}) {
    const Result r = run_cli(sub + " --help");
    EXPECT_EQ(r.code, 0) << sub;
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << sub;
  }
  EXPECT_NE(run_cli("sample --help").out.find("metres"), std::string::npos);
}

TEST(Cli, PermissionDeniedIsReported) {
  test::TempDir dir;
  const std::string locked = dir.file("locked.pcd");
  test::write_bytes(locked, "VERSION 0.7\n");
  ASSERT_EQ(::chmod(locked.c_str(), 0), 0);
  // As root every file is readable, so the check runs as the unprivileged user 'nobody'.
  const std::string prefix =
      ::geteuid() == 0 ? "setpriv --reuid=nobody --regid=nogroup --clear-groups " : "";
  if (::geteuid() == 0 && std::system("command -v setpriv >/dev/null") != 0) {
    GTEST_SKIP() << "running as root without setpriv";
  }
  // A checkout under a private folder (mktemp -d is 0700) is not reachable for 'nobody'.
  if (::geteuid() == 0 &&
      std::system((prefix + "test -x " + std::string(CLOUDFORGE_CLI_PATH)).c_str()) != 0) {
    GTEST_SKIP() << "user 'nobody' cannot run " << CLOUDFORGE_CLI_PATH;
  }
  const Result r = run_cli("info " + locked, prefix);
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("locked.pcd: permission denied"), std::string::npos) << r.err;
}

TEST(Cli, FilterSubcommandsComeFromTheStageSchema) {
  test::TempDir dir;
  ASSERT_EQ(run_cli("sample " + dir.path().string() + " --scans 1 --width 20 --height 10").code, 0);
  const std::string in = dir.file("scan_00.pcd"), out = dir.file("moved.pcd");
  Result r =
      run_cli("filter transform " + in + " " + out + " --matrix 1,0,0,2,0,1,0,0,0,0,1,0,0,0,0,1");
  ASSERT_EQ(r.code, 0) << r.err;
  const PointCloud a = read_pcd(in), b = read_pcd(out);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a.points[i].allFinite()) {
      EXPECT_FLOAT_EQ(b.points[i].x(), a.points[i].x() + 2.0f);
    }
  }
  r = run_cli("filter delay " + in + " " + out + " --seconds abc");
  EXPECT_EQ(r.code, 2);  // a bad option value is a usage error
  EXPECT_NE(r.err.find("--seconds abc: expected a number in [0, 3600], got \"abc\""),
            std::string::npos)
      << r.err;
  EXPECT_EQ(run_cli("filter nosuchfilter a.pcd b.pcd").code, 2);
}

TEST(Cli, InfoShowsTheGlobalShiftOfASurveyCloud) {
  test::TempDir dir;
  test::write_bytes(dir.file("utm.xyz"),
                    "# x y z\n500000.123 4100000.456 12.345\n500001.5 4100002.25 13\n");
  Result r = run_cli("info " + dir.file("utm.xyz"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("origin     500000 4100000 0"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("bbox min   500000.123 4100000.456 12.345"), std::string::npos) << r.out;
  // convert keeps the millimetres (PCD x y z as F 8), and info on the PCD says the same.
  ASSERT_EQ(run_cli("convert " + dir.file("utm.xyz") + " " + dir.file("utm.pcd")).code, 0);
  r = run_cli("info --json " + dir.file("utm.pcd"));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out)[0];
  EXPECT_EQ(j["origin"], nlohmann::json::array({500000.0, 4100000.0, 0.0}));
  EXPECT_NEAR(j["bbox"]["max"][0].get<double>(), 500001.5, 1e-6);
  EXPECT_NEAR(j["bbox"]["min"][1].get<double>(), 4100000.456, 1e-6);
  // A small cloud has no origin line or key.
  test::write_bytes(dir.file("small.xyz"), "1 2 3\n4 5 6\n");
  r = run_cli("info --json " + dir.file("small.xyz"));
  EXPECT_FALSE(nlohmann::json::parse(r.out)[0].contains("origin"));
}
