// What the hostile review of issue 11's CLI changes broke, each now refused or kept exact: event
// logs that destroyed files, text round trips of large coordinates, PLY clouds losing their
// global shift in convert, merges across sites.
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "cli/cli_runner.hpp"
#include "cloudforge/core/concatenate.hpp"
#include "cloudforge/io/text/xyz.hpp"
#include "support/test_support.hpp"

using namespace cloudforge;
using test::run_cli;
namespace fs = std::filesystem;

namespace {

std::string write_pipeline(const test::TempDir& dir, const std::string& in) {
  const std::string p = dir.file("p.json");
  std::ofstream(p) << R"([{"type": "readers.xyz", "filename": ")" << in
                   << R"("}, {"type": "writers.xyz", "filename": ")" << dir.file("out.xyz")
                   << R"("}])";
  return p;
}

}  // namespace

// --events was checked by path only and truncated whatever it named.
TEST(CliReviewFixes, EventLogsNeverDestroyFiles) {
  test::TempDir dir;
  const std::string in = dir.file("in.xyz");
  test::write_bytes(in, "1 2 3\n4 5 6\n");
  const std::string p = write_pipeline(dir, in);
  const std::string before = test::read_bytes(in);
  ASSERT_EQ(::link(in.c_str(), dir.file("hard.xyz").c_str()), 0);
  test::write_bytes(dir.file("data.pcd"), "not really, but named like data");
  test::write_bytes(dir.file("ro.jsonl"), "old log");
  ::chmod(dir.file("ro.jsonl").c_str(), 0444);
  const std::string pipeline_text = test::read_bytes(p);
  for (const std::string& log : {dir.file("hard.xyz"), p, dir.file("data.pcd")}) {
    const test::CliResult r = run_cli("run " + p + " --events " + log);
    EXPECT_EQ(r.code, 1) << log << "\n" << r.err;
    EXPECT_NE(r.err.find("--events"), std::string::npos) << r.err;
  }
  if (::access(dir.file("ro.jsonl").c_str(), W_OK) != 0) {  // root may write anything
    EXPECT_EQ(run_cli("run " + p + " --events " + dir.file("ro.jsonl")).code, 1);
  }
  EXPECT_EQ(test::read_bytes(in), before);
  EXPECT_EQ(test::read_bytes(p), pipeline_text);
  EXPECT_EQ(test::read_bytes(dir.file("data.pcd")), "not really, but named like data");
  // A hard link of the input is the input for writers too.
  std::ofstream(dir.file("p2.json"))
      << R"([{"type": "readers.xyz", "filename": ")" << in
      << R"("}, {"type": "writers.xyz", "filename": ")" << dir.file("hard.xyz") << R"("}])";
  EXPECT_EQ(run_cli("run " + dir.file("p2.json")).code, 1);
  EXPECT_EQ(run_cli("run " + p + " --events " + dir.file("run.jsonl") + " -q").code, 0);
}

// Shortest float text (4100000.2 for the float 4100000.25) read back as double is another value,
// and a shifted one: the text writers print the float's exact value above 1e5 m.
TEST(CliReviewFixes, LargeFloatCoordinatesSurviveTextRoundTrips) {
  test::TempDir dir;
  test::write_bytes(dir.file("k.xyz"), "500000.5 4100000.25 0\n1234567.125 0 0\n");
  ASSERT_EQ(run_cli("convert " + dir.file("k.xyz") + " " + dir.file("k2.xyz")).code, 0);
  ASSERT_EQ(run_cli("convert " + dir.file("k2.xyz") + " " + dir.file("k3.obj") + " -q").code, 0);
  const PointCloud back = read_xyz(dir.file("k2.xyz"));
  EXPECT_EQ(back.origin, Eigen::Vector3d::Zero());
  EXPECT_EQ(back.points[0], Eigen::Vector3f(500000.5f, 4100000.25f, 0.0f));
  EXPECT_EQ(back.points[1].x(), 1234567.125f);
  EXPECT_NE(test::read_bytes(dir.file("k3.obj")).find("v 500000.5 4100000.25 0"), std::string::npos)
      << test::read_bytes(dir.file("k3.obj"));
}

// convert read every PLY as a mesh, and meshes have no global shift: 50 cm lost silently.
TEST(CliReviewFixes, ConvertKeepsTheShiftOfAPlyCloud) {
  test::TempDir dir;
  test::write_bytes(dir.file("sh.xyz"),
                    "500000.123 4100000.456 12.789\n500001.125 4100001.457 13.001\n");
  ASSERT_EQ(run_cli("convert " + dir.file("sh.xyz") + " " + dir.file("a.ply") + " -q").code, 0);
  const test::CliResult r = run_cli("convert " + dir.file("a.ply") + " " + dir.file("b.xyz"));
  ASSERT_EQ(r.code, 0) << r.err;
  const PointCloud back = read_xyz(dir.file("b.xyz"));
  ASSERT_EQ(back.size(), 2u);
  const Eigen::Vector3d first = back.origin + back.points[0].cast<double>();
  EXPECT_NEAR(first.x(), 500000.123, 1e-6);
  EXPECT_NEAR(first.y(), 4100000.456, 1e-6);
}

// A merge across sites re-expresses points far from the first origin: said, not silent.
TEST(CliReviewFixes, MergesAcrossSitesAreNoted) {
  PointCloud local;
  local.points = {{0.0123f, 0.0456f, 0.0789f}};
  PointCloud survey;
  survey.origin = {500000, 4100000, 0};
  survey.points = {{1.467f, 8.93f, 12.764f}};
  const PointCloud* both[] = {&local, &survey};
  const MergeResult m = merge_clouds(both);
  bool noted = false;
  for (const std::string& n : m.notes) noted = noted || n.find("100 km") != std::string::npos;
  EXPECT_TRUE(noted);
  const PointCloud* same_site[] = {&survey, &survey};
  for (const std::string& n : merge_clouds(same_site).notes) {
    EXPECT_EQ(n.find("100 km"), std::string::npos) << n;
  }
}

// Issue 11 #11 for pipeline files: a stage type or parameter name from the JSON reached the
// terminal raw (an escape sequence could clear it or recolour it).
TEST(CliReviewFixes, PipelineNamesAreEscapedInErrors) {
  test::TempDir dir;
  std::ofstream(dir.file("e.json"))
      << "[{\"type\": \"readers.xyz\\u001b[2J\", \"filename\": \"a.xyz\"}, "
         "{\"type\": \"writers.xyz\", \"bad\\u001bkey\": 1, "
         "\"filename\": \"b.xyz\"}]";
  const test::CliResult r = run_cli("validate " + dir.file("e.json"));
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.err.find('\x1b'), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("\\x1b"), std::string::npos) << r.err;
}
