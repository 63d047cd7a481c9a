// `cloudforge run --workdir` as a cache: reuse by default, --no-cache, --resume as an alias,
// --cache-budget and the summary line that says what was reused.
#include <gtest/gtest.h>

#include <fstream>

#include "cli/cli_runner.hpp"
#include "support/test_support.hpp"

using namespace cloudforge;
using test::run_cli;

namespace {

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

struct Folder {
  test::TempDir dir;
  std::string pipeline = dir.file("p.json");
  Folder() {
    std::ofstream(pipeline) << R"([
      {"type": "synth.range_scan", "tag": "scan", "width": 32, "height": 24},
      {"type": "filters.delay", "tag": "late", "seconds": 0},
      {"type": "writers.pcd", "tag": "out", "filename": "${out}/out.pcd"}])";
  }
  std::string run(const std::string& flags) const {
    return "run " + pipeline + " --var out=" + dir.path().string() + " --workdir " +
           dir.file("work") + " " + flags;
  }
};

}  // namespace

TEST(CliRunCache, ASecondRunReusesAndSaysSo) {
  Folder f;
  auto r = run_cli(f.run(""));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(has(r.out, "reused 0 stages, ran 3")) << r.out;
  r = run_cli(f.run(""));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(has(r.out, "reused 3 stages, ran 0")) << r.out;
  EXPECT_TRUE(has(r.out, "(budget 2.0 GiB")) << r.out;
  r = run_cli(f.run("--set late.seconds=0.001"));
  EXPECT_TRUE(has(r.out, "reused 1 stage, ran 2")) << r.out;
  EXPECT_TRUE(has(r.err, "  cached    scan")) << r.err;  // the plain lines say it too
  // --resume, from older scripts, is the default now.
  r = run_cli(f.run("--resume"));
  EXPECT_TRUE(has(r.out, "reused 3 stages, ran 0")) << r.out;
}

TEST(CliRunCache, NoCacheRecomputesEverything) {
  Folder f;
  ASSERT_EQ(run_cli(f.run("")).code, 0);
  const auto r = run_cli(f.run("--no-cache"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(has(r.out, "reused 0 stages, ran 3")) << r.out;
  EXPECT_NE(run_cli(f.run("--no-cache --resume")).code, 0);  // contradictory
}

TEST(CliRunCache, TheBudgetTakesUnitsAndEvicts) {
  Folder f;
  ASSERT_EQ(run_cli(f.run("--cache-budget 0")).code, 0);
  const auto r = run_cli(f.run("--cache-budget 0 --set late.seconds=0.001"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(has(r.out, "(budget 0 B, 2 older evicted)")) << r.out;  // late and its writer
  EXPECT_EQ(run_cli(f.run("--cache-budget 1.5GiB")).code, 0);
  EXPECT_EQ(run_cli(f.run("--keep-intermediate")).code, 0);
  for (const char* bad : {"500", "2GB", "lots", "-1MiB"}) {
    const auto e = run_cli(f.run(std::string("--cache-budget ") + bad));
    EXPECT_EQ(e.code, 2) << bad;  // a usage error
    EXPECT_TRUE(has(e.err, "--cache-budget")) << e.err;
  }
  EXPECT_NE(run_cli(f.run("--keep-intermediate --cache-budget 1GiB")).code, 0);
  EXPECT_NE(
      run_cli("run " + f.pipeline + " --var out=" + f.dir.path().string() + " --no-cache").code,
      0);  // needs --workdir
}
