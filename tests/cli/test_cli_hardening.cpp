// The CLI front end of issue 11: usage errors exit 2 naming the option, unknown commands suggest
// names, bare boolean flags, meshes that keep their faces, file checks, no leftover temp folder.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <thread>

#include <gtest/gtest.h>

#include "cli/cli_runner.hpp"
#include "cloudforge/io/obj/obj.hpp"
#include "cloudforge/io/pcd/pcd.hpp"
#include "cloudforge/io/ply/ply.hpp"
#include "support/shapes.hpp"
#include "support/test_support.hpp"

extern char** environ;

using namespace cloudforge;

namespace {

using Result = test::CliResult;
using test::run_cli;

bool has(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

std::size_t lines(const std::string& s) {
  std::size_t n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

// A small organized scan from `cloudforge sample` (its first pixels are NaN).
std::string sample_scan(const test::TempDir& dir) {
  const Result r = run_cli("sample " + dir.file("s") + " --scans 1 --width 40 --height 30 -q");
  EXPECT_EQ(r.code, 0) << r.err;
  return dir.file("s/scan_00.pcd");
}

}  // namespace

TEST(CliHardening, DeeplyNestedPipelineIsOneErrorLineNotACrash) {
  test::TempDir dir;
  test::write_bytes(dir.file("d.json"), std::string(20000, '[') + std::string(20000, ']'));
  const Result r = run_cli("validate " + dir.file("d.json"));
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_EQ(lines(r.err), 1u) << r.err;
  EXPECT_TRUE(has(r.err, "cloudforge: error: " + dir.file("d.json") +
                             ":1:65: JSON nesting deeper than 64 levels at byte 64"))
      << r.err;
}

TEST(CliHardening, NumberOverflowNamesFileAndLine) {
  test::TempDir dir;
  test::write_bytes(dir.file("p.json"),
                    "[\"a.pcd\",\n{\"type\": \"filters.delay\", \"seconds\": 1e400}, \"o.ply\"]");
  const Result r = run_cli("validate " + dir.file("p.json"));
  EXPECT_EQ(r.code, 1);
  EXPECT_TRUE(has(r.err, dir.file("p.json") + ":2:")) << r.err;
  EXPECT_TRUE(has(r.err, "number overflow")) << r.err;
}

TEST(CliHardening, RepeatedVarIsAUsageError) {
  test::TempDir dir;
  test::write_bytes(dir.file("p.json"),
                    R"([{"type": "synth.range_scan", "width": 8, "height": 6}, "${out}"])");
  const Result r = run_cli("run " + dir.file("p.json") + " --var out=" + dir.file("a.pcd") +
                           " --var out=" + dir.file("b.pcd"));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(has(r.err, "out is already set to")) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("a.pcd")));
  EXPECT_FALSE(std::filesystem::exists(dir.file("b.pcd")));
}

// An empty value turned "${out}/s.pcd" into "/s.pcd" (the hostile user's run wrote to /).
TEST(CliHardening, EmptyVarIsAUsageError) {
  test::TempDir dir;
  test::write_bytes(dir.file("p.json"),
                    R"([{"type": "synth.range_scan", "width": 8, "height": 6}, "${out}/s.pcd"])");
  const Result r = run_cli("run " + dir.file("p.json") + " --var out=");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(has(r.err, "the value is empty")) << r.err;
}

TEST(CliHardening, EventsOnAnOutputOrAnOutputOnTheInputIsRefused) {
  test::TempDir dir;
  const std::string scan = sample_scan(dir);
  const std::string before = test::read_bytes(scan);
  test::write_bytes(
      dir.file("p.json"),
      R"([{"type": "synth.range_scan", "width": 8, "height": 6}, ")" + dir.file("o.pcd") + "\"]");
  Result r = run_cli("run " + dir.file("p.json") + " --events " + dir.file("o.pcd"));
  EXPECT_EQ(r.code, 1);
  EXPECT_TRUE(has(r.err, "--events: '" + dir.file("o.pcd") + "' is also the output of writer"))
      << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("o.pcd")));
  r = run_cli(
      "run pipelines/convert.json --input " + scan + " --output " + dir.file("s/../s/scan_00.pcd"),
      "cd " + std::string(CLOUDFORGE_FIXTURES_DIR) + "/../.. && ");
  EXPECT_EQ(r.code, 1);
  EXPECT_TRUE(has(r.err, "is also the input of reader")) << r.err;
  EXPECT_EQ(test::read_bytes(scan), before);
}

TEST(CliHardening, MissingOutputFolderIsRefusedUnlessMkdir) {
  test::TempDir dir;
  test::write_bytes(
      dir.file("p.json"),
      R"([{"type": "synth.range_scan", "width": 8, "height": 6}, "${out}/deep/o.pcd"])");
  Result r = run_cli("run " + dir.file("p.json") + " --var out=" + dir.file("typo") + " -q");
  EXPECT_EQ(r.code, 1);
  EXPECT_TRUE(has(r.err, "does not exist: create it, or run with --mkdir")) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("typo")));
  r = run_cli("validate " + dir.file("p.json") + " --var out=" + dir.file("typo") + " --mkdir -q");
  EXPECT_EQ(r.code, 0) << r.err;
  r = run_cli("run " + dir.file("p.json") + " --var out=" + dir.file("typo") + " --mkdir -q");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(dir.file("typo/deep/o.pcd")));
}

TEST(CliHardening, MissingRequiredFilterOptionIsAUsageError) {
  test::TempDir dir;
  const std::string scan = sample_scan(dir);
  const Result r = run_cli("filter crop_prism " + scan + " " + dir.file("o.pcd"));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(has(r.err, "--polygon")) << r.err;
  EXPECT_FALSE(has(r.err, "pipeline[")) << r.err;
}

TEST(CliHardening, BadOptionValueIsAUsageError) {
  test::TempDir dir;
  const std::string scan = sample_scan(dir);
  Result r = run_cli("filter voxel " + scan + " " + dir.file("o.pcd") + " --voxel-size abc");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(has(r.err, "--voxel-size abc: expected a number")) << r.err;
  test::write_bytes(dir.file("p.json"), R"([{"type": "synth.range_scan"}, "o.pcd"])");
  r = run_cli("validate " + dir.file("p.json") + " --set synth.range_scan.width=abc");
  EXPECT_EQ(r.code, 2) << r.err;
  r = run_cli("validate " + dir.file("p.json") + " --set nodot");
  EXPECT_EQ(r.code, 2) << r.err;
}

TEST(CliHardening, UnknownCommandsSuggestNames) {
  Result r = run_cli("nosuch");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(has(r.err, "unknown command 'nosuch'")) << r.err;
  r = run_cli("normls a.pcd b.pcd");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(has(r.err, "unknown command 'normls' (did you mean 'normals'?)")) << r.err;
  r = run_cli("filter sor a.pcd b.pcd");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(has(r.err, "unknown filter command 'sor'")) << r.err;
  EXPECT_TRUE(has(r.err, "statistical_outlier")) << r.err;
  r = run_cli("--threads 2 filter voxl a.pcd b.pcd");
  EXPECT_TRUE(has(r.err, "(did you mean 'voxel'?)")) << r.err;
}

TEST(CliHardening, DashedFilterNamesAndBareBooleanFlags) {
  test::TempDir dir;
  const std::string scan = sample_scan(dir);
  Result r = run_cli("filter statistical-outlier " + scan + " " + dir.file("a.pcd") +
                     " --keep-organized -q");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(read_pcd(dir.file("a.pcd")).height, 30u);  // organized layout kept
  r = run_cli("filter statistical_outlier " + scan + " " + dir.file("b.pcd") +
              " --keep-organized=false -q");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(read_pcd(dir.file("b.pcd")).height, 1u);
}

TEST(CliHardening, FilterRefusesWritingItsInputInItsOwnWords) {
  test::TempDir dir;
  const std::string scan = sample_scan(dir);
  const std::string before = test::read_bytes(scan);
  Result r = run_cli("filter voxel " + scan + " " + scan + " --voxel-size 0.1");
  EXPECT_EQ(r.code, 1);
  EXPECT_TRUE(has(r.err, "cloudforge: error: filters.voxel: output: '" + scan +
                             "' is also the input: writing it would destroy the input"))
      << r.err;
  EXPECT_EQ(test::read_bytes(scan), before);
  r = run_cli("filter voxel " + scan + " " + dir.file("nope/o.pcd") + " --voxel-size 0.1");
  EXPECT_EQ(r.code, 1);
  EXPECT_TRUE(
      has(r.err, "filters.voxel: output: '" + dir.file("nope/o.pcd") + "' cannot be written"))
      << r.err;
  EXPECT_FALSE(has(r.err, "pipeline[")) << r.err;
}

TEST(CliHardening, FarthestWorksWithItsDefaultsOnAnOrganizedScan) {
  test::TempDir dir;
  const std::string scan = sample_scan(dir);
  const Result r = run_cli("filter farthest " + scan + " " + dir.file("f.pcd") + " --count 20 -q");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(read_pcd(dir.file("f.pcd")).size(), 20u);
}

TEST(CliHardening, MeshesKeepTheirFaces) {
  test::TempDir dir;
  write_obj(dir.file("tri.obj"), test::unit_square_mesh());
  const std::string tri = dir.file("tri.obj");
  Result r = run_cli("filter transform " + tri + " " + dir.file("moved.obj") +
                     " --matrix 1,0,0,2,0,1,0,0,0,0,1,0,0,0,0,1 -q");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(read_obj(dir.file("moved.obj")).triangles.size(), 2u);
  r = run_cli("normals " + tri + " " + dir.file("n.ply") + " --k 4 -q");
  ASSERT_EQ(r.code, 0) << r.err;
  const TriangleMesh n = read_ply_mesh(dir.file("n.ply"));
  EXPECT_EQ(n.triangles.size(), 2u);
  EXPECT_EQ(n.vertex_normals.size(), 4u);
  r = run_cli("filter voxel " + tri + " " + dir.file("v.pcd") + " --voxel-size 0.5");
  EXPECT_EQ(r.code, 1);
  EXPECT_TRUE(has(r.err,
                  "filters.voxel takes a point cloud; got a mesh from input: `cloudforge "
                  "convert` " +
                      tri + " to .pcd first"))
      << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("v.pcd")));
  r = run_cli(
      "run pipelines/convert.json --input " + tri + " --output " + dir.file("t.ply") + " -q",
      "cd " + std::string(CLOUDFORGE_FIXTURES_DIR) + "/../.. && ");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(read_ply_mesh(dir.file("t.ply")).triangles.size(), 2u);
}

TEST(CliHardening, MonitorWithoutWorkdirRemovesItsTemporaryRunFolder) {
  test::TempDir dir, tmp;
  test::write_bytes(
      dir.file("p.json"),
      R"([{"type": "synth.range_scan", "width": 8, "height": 6}, ")" + dir.file("o.pcd") + "\"]");
  std::vector<std::string> args = {
      CLOUDFORGE_CLI_PATH, "run", dir.file("p.json"), "--monitor", "--port", "0", "-q"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::vector<std::string> env_text;
  for (char** e = environ; *e != nullptr; ++e) {
    if (std::string(*e).rfind("TMPDIR=", 0) != 0) env_text.emplace_back(*e);
  }
  env_text.push_back("TMPDIR=" + tmp.path().string());
  std::vector<char*> envp;
  for (auto& e : env_text) envp.push_back(e.data());
  envp.push_back(nullptr);
  const std::string log = dir.file("log");
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  pid_t pid = -1;
  ASSERT_EQ(posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), envp.data()), 0);
  posix_spawn_file_actions_destroy(&actions);
  bool finished = false;
  for (int i = 0; i < 3000 && !finished; ++i) {
    finished = has(test::read_bytes(log), "the monitor stays at");
    if (!finished) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_TRUE(finished) << test::read_bytes(log);
  EXPECT_FALSE(std::filesystem::is_empty(tmp.path()));  // the run folder while it serves
  ::kill(pid, SIGINT);
  int status = 0;
  ::waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFEXITED(status)) << status;
  EXPECT_TRUE(std::filesystem::is_empty(tmp.path())) << test::read_bytes(log);
}

// Issue 11: filter / normals / features take convert's encoding flags and --force; a flag the
// output format lacks is an error naming it before anything is read; what the output format
// cannot store is a note, as in convert.
TEST(CliHardening, FilterCommandsTakeTheEncodingFlagsAndForce) {
  test::TempDir dir;
  const std::string scan = sample_scan(dir);
  Result r =
      run_cli("filter voxel " + scan + " " + dir.file("a.pcd") + " --voxel-size 0.1 --ascii -q");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(has(test::read_bytes(dir.file("a.pcd")), "DATA ascii"));
  r = run_cli("normals " + scan + " " + dir.file("n.pcd") + " --k 8 --compressed -q");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(has(test::read_bytes(dir.file("n.pcd")), "DATA binary_compressed"));
  r = run_cli("filter voxel " + scan + " " + dir.file("b.ply") +
              " --voxel-size 0.1 --big-endian -q");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(has(test::read_bytes(dir.file("b.ply")), "format binary_big_endian"));
  r = run_cli("filter voxel " + scan + " " + dir.file("c.obj") + " --voxel-size 0.1 --binary");
  EXPECT_EQ(r.code, 1);
  EXPECT_TRUE(has(r.err, "--binary")) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("c.obj")));
  // A read-only output is kept unless --force.
  std::filesystem::permissions(dir.file("a.pcd"), std::filesystem::perms::owner_read);
  if (::access(dir.file("a.pcd").c_str(), W_OK) != 0) {  // root may write anything
    r = run_cli("filter voxel " + scan + " " + dir.file("a.pcd") + " --voxel-size 0.2 -q");
    EXPECT_EQ(r.code, 1) << r.err;
  }
  r = run_cli("filter voxel " + scan + " " + dir.file("a.pcd") + " --voxel-size 0.2 --force -q");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(has(test::read_bytes(dir.file("a.pcd")), "DATA ascii"));  // replaced: binary
  // PLY keeps no organized layout: said, not dropped silently.
  r = run_cli("filter pass_through " + scan + " " + dir.file("p.ply") +
              " --field z --min -100 --max 100 --keep-organized");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(has(r.err, "note:")) << r.err;
}
