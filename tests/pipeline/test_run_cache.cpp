// The run folder as a cache: only what changed runs again, writers whose file went run again,
// a changed reader file reruns what follows it, the budget evicts the least recently used, and
// reused results equal recomputed ones.
#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "cloudforge/core/error.hpp"
#include "cloudforge/io/pcd/pcd.hpp"
#include "cloudforge/pipeline/executor.hpp"
#include "pipeline/run_store.hpp"
#include "support/test_support.hpp"

using namespace cloudforge;
using namespace cloudforge::pipeline;

namespace {

// scan -> move -> late -> out.pcd, and a second writer of the scan itself.
const char* kChain = R"([
  {"type": "synth.range_scan", "tag": "scan", "width": 40, "height": 30},
  {"type": "writers.pcd", "tag": "raw", "filename": "${d}/raw.pcd"},
  {"type": "filters.transform", "tag": "move", "inputs": "scan",
   "matrix": [1,0,0,2, 0,1,0,0, 0,0,1,0, 0,0,0,1]},
  {"type": "filters.delay", "tag": "late", "seconds": 0},
  {"type": "writers.pcd", "tag": "out", "filename": "${d}/out.pcd"}])";

Pipeline make(const test::TempDir& dir, std::vector<std::pair<std::string, std::string>> set = {},
              const char* text = kChain) {
  PipelineOverrides o;
  o.variables = {{"d", dir.path().string()}};
  o.set = std::move(set);
  return parse_pipeline(text, "p.json", StageRegistry::builtin(), o);
}

RunOptions in_folder(const test::TempDir& dir) {
  RunOptions o;
  o.workdir = dir.path() / "run";
  return o;
}

// The tags of the stages that ran (not reused).
std::set<std::string> ran(const RunReport& r) {
  EXPECT_TRUE(r.ok) << r.error;
  std::set<std::string> tags;
  for (const StageReport& s : r.stages) {
    if (s.status == StageStatus::Done) tags.insert(s.tag);
  }
  return tags;
}

using Tags = std::set<std::string>;

}  // namespace

TEST(RunCache, ASecondRunInTheSameFolderReusesEverything) {
  test::TempDir dir;
  const RunOptions o = in_folder(dir);
  EXPECT_EQ(ran(run_pipeline(make(dir), o)), (Tags{"scan", "raw", "move", "late", "out"}));
  const RunReport again = run_pipeline(make(dir), o);
  EXPECT_EQ(ran(again), Tags{});
  EXPECT_EQ(again.cache.reused, 5u);
  EXPECT_EQ(again.cache.ran, 0u);
  EXPECT_GT(again.cache.bytes, 0u);
}

TEST(RunCache, ChangingTheLastStageRunsOnlyIt) {
  test::TempDir dir;
  const RunOptions o = in_folder(dir);
  ASSERT_TRUE(run_pipeline(make(dir), o).ok);
  // The writer is the last stage: a new encoding rewrites its file and nothing else runs.
  EXPECT_EQ(ran(run_pipeline(make(dir, {{"out.encoding", "ascii"}}), o)), Tags{"out"});
  // The last processing stage: it and the writer after it.
  EXPECT_EQ(ran(run_pipeline(make(dir, {{"out.encoding", "ascii"}, {"late.seconds", "0.001"}}), o)),
            (Tags{"late", "out"}));
}

TEST(RunCache, ChangingTheFirstStageRunsEverything) {
  test::TempDir dir;
  const RunOptions o = in_folder(dir);
  ASSERT_TRUE(run_pipeline(make(dir), o).ok);
  EXPECT_EQ(ran(run_pipeline(make(dir, {{"scan.width", "41"}}), o)),
            (Tags{"scan", "raw", "move", "late", "out"}));
  EXPECT_EQ(read_pcd(dir.file("out.pcd")).size(), 41u * 30);
}

TEST(RunCache, AnotherBuildOfTheToolRunsEverything) {
  test::TempDir dir;
  RunOptions o = in_folder(dir);
  ASSERT_TRUE(run_pipeline(make(dir), o).ok);
  o.tool_id = "cloudforge 9.9.9 build other";
  EXPECT_EQ(ran(run_pipeline(make(dir), o)), (Tags{"scan", "raw", "move", "late", "out"}));
  EXPECT_NE(tool_build_id().find("cloudforge "), std::string::npos) << tool_build_id();
}

TEST(RunCache, AWriterWhoseFileWentOrChangedRunsAgainAlone) {
  test::TempDir dir;
  const RunOptions o = in_folder(dir);
  ASSERT_TRUE(run_pipeline(make(dir), o).ok);
  const std::string written = test::read_bytes(dir.file("out.pcd"));
  std::filesystem::remove(dir.file("out.pcd"));
  EXPECT_EQ(ran(run_pipeline(make(dir), o)), Tags{"out"});
  EXPECT_EQ(test::read_bytes(dir.file("out.pcd")), written);
  // Changed by hand since: written again, the same bytes as before.
  test::write_bytes(dir.file("raw.pcd"), "not what the writer wrote");
  EXPECT_EQ(ran(run_pipeline(make(dir), o)), Tags{"raw"});
  EXPECT_NE(test::read_bytes(dir.file("raw.pcd")), "not what the writer wrote");
  // The same size, one byte changed: written again.
  std::string flipped = test::read_bytes(dir.file("out.pcd"));
  flipped.back() = static_cast<char>(flipped.back() ^ 1);
  test::write_bytes(dir.file("out.pcd"), flipped);
  EXPECT_EQ(ran(run_pipeline(make(dir), o)), Tags{"out"});
  EXPECT_EQ(test::read_bytes(dir.file("out.pcd")), written);
  // Touched but unchanged: still reused.
  std::filesystem::last_write_time(dir.file("out.pcd"),
                                   std::filesystem::file_time_type::clock::now());
  EXPECT_EQ(ran(run_pipeline(make(dir), o)), Tags{});
}

TEST(RunCache, AChangedReaderFileRerunsEverythingAfterIt) {
  test::TempDir dir;
  write_pcd(dir.file("in.pcd"), test::random_cloud(500, 1, false));
  const char* text = R"([
    {"type": "readers.pcd", "tag": "read", "filename": "${d}/in.pcd"},
    {"type": "filters.transform", "tag": "move", "matrix": [1,0,0,2, 0,1,0,0, 0,0,1,0, 0,0,0,1]},
    {"type": "writers.pcd", "tag": "out", "filename": "${d}/out.pcd"}])";
  const RunOptions o = in_folder(dir);
  EXPECT_EQ(ran(run_pipeline(make(dir, {}, text), o)), (Tags{"read", "move", "out"}));
  EXPECT_EQ(ran(run_pipeline(make(dir, {}, text), o)), Tags{});  // the file is not even read
  write_pcd(dir.file("in.pcd"), test::random_cloud(500, 2, false));
  EXPECT_EQ(ran(run_pipeline(make(dir, {}, text), o)), (Tags{"read", "move", "out"}));
  const PointCloud in = read_pcd(dir.file("in.pcd")), out = read_pcd(dir.file("out.pcd"));
  ASSERT_EQ(out.size(), in.size());
  EXPECT_NEAR(out.points[0].x(), in.points[0].x() + 2, 1e-5f);
}

TEST(RunCache, AChangedFileAStageReadsRerunsIt) {
  test::TempDir dir;
  const std::string poses = dir.file("poses.txt");
  test::write_bytes(poses, "1 0 0 1\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
  const char* text = R"([
    {"type": "synth.range_scan", "tag": "scan", "width": 16, "height": 12},
    {"type": "registration.apply", "tag": "apply", "poses": "${d}/poses.txt", "index": 0},
    {"type": "writers.pcd", "tag": "out", "filename": "${d}/out.pcd"}])";
  const RunOptions o = in_folder(dir);
  ASSERT_EQ(ran(run_pipeline(make(dir, {}, text), o)), (Tags{"scan", "apply", "out"}));
  EXPECT_EQ(ran(run_pipeline(make(dir, {}, text), o)), Tags{});
  test::write_bytes(poses, "1 0 0 3\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");  // the same size
  EXPECT_EQ(ran(run_pipeline(make(dir, {}, text), o)), (Tags{"apply", "out"}));
}

TEST(RunCache, ReusedResultsEqualRecomputedOnes) {
  test::TempDir cached, fresh;
  RunOptions o = in_folder(cached);
  ASSERT_TRUE(run_pipeline(make(cached), o).ok);
  // Reused upstream results feed a changed late stage ...
  EXPECT_EQ(ran(run_pipeline(make(cached, {{"late.seconds", "0.001"}}), o)), (Tags{"late", "out"}));
  // ... and give the bytes a run without a folder gives, and so does --no-cache.
  ASSERT_TRUE(run_pipeline(make(fresh, {{"late.seconds", "0.001"}})).ok);
  EXPECT_EQ(test::read_bytes(cached.file("out.pcd")), test::read_bytes(fresh.file("out.pcd")));
  o.reuse = false;
  EXPECT_EQ(ran(run_pipeline(make(cached, {{"late.seconds", "0.001"}}), o)),
            (Tags{"scan", "raw", "move", "late", "out"}));
  EXPECT_EQ(test::read_bytes(cached.file("out.pcd")), test::read_bytes(fresh.file("out.pcd")));
}

TEST(RunCache, ATinyBudgetEvictsEarlierRunsButNeverTheCurrentOne) {
  test::TempDir dir;
  RunOptions o = in_folder(dir);
  o.cache_budget_bytes = 1;
  const RunReport first = run_pipeline(make(dir), o);
  ASSERT_TRUE(first.ok);
  EXPECT_EQ(first.cache.evicted, 0u);  // over budget, but all of it is this run's
  // Another late stage: the first run's late result (and its preview) goes.
  const RunReport second = run_pipeline(make(dir, {{"late.seconds", "0.001"}}), o);
  EXPECT_EQ(ran(second), (Tags{"late", "out"}));
  EXPECT_GE(second.cache.evicted, 1u);
  // Back to the first value: late runs again (evicted), scan and move are still reused.
  EXPECT_EQ(ran(run_pipeline(make(dir), o)), (Tags{"late", "out"}));
  test::TempDir fresh;
  ASSERT_TRUE(run_pipeline(make(fresh)).ok);
  EXPECT_EQ(test::read_bytes(dir.file("out.pcd")), test::read_bytes(fresh.file("out.pcd")));
}

TEST(RunCache, TheBudgetEvictsTheLeastRecentlyUsedFirst) {
  test::TempDir dir;
  const detail::RunStore store(dir.path());
  PointCloud cloud = test::random_cloud(1000, 3, false);
  const auto now = std::filesystem::file_time_type::clock::now();
  std::uint64_t one = 0;
  for (std::uint64_t key : {1, 2, 3, 4}) {
    store.save(key, Data::of(cloud));
    const auto file = dir.path() / "stages" / (detail::key_text(key) + ".pcd");
    one = std::filesystem::file_size(file);
    // Used in the order 4, 3, 1, 2 (oldest first); 4 is also this run's, so it stays.
    const int age = key == 4 ? 40 : key == 3 ? 30 : key == 1 ? 20 : 10;
    std::filesystem::last_write_time(file, now - std::chrono::hours(age));
  }
  const detail::CacheUse use = store.keep_within(2 * one + one / 2, {4});
  EXPECT_EQ(use.evicted, 2u);
  EXPECT_EQ(use.results, 2u);
  EXPECT_EQ(use.bytes, 2 * one);
  for (std::uint64_t key : {1, 2, 3, 4}) {
    EXPECT_EQ(std::filesystem::exists(dir.path() / "stages" / (detail::key_text(key) + ".pcd")),
              key == 2 || key == 4)
        << key;
  }
}

TEST(RunCache, FilesDifferingOnlyInTopBitsHashApart) {
  test::TempDir dir;
  // Two floats' signs flipped (bit 63 of two 8-byte words): a multiply-only hash missed it.
  std::string a(16, '\0'), b(16, '\0');
  b[7] = static_cast<char>(0x80);
  b[15] = static_cast<char>(0x80);
  test::write_bytes(dir.file("a"), a);
  test::write_bytes(dir.file("b"), b);
  EXPECT_NE(detail::hash_file(dir.file("a")), detail::hash_file(dir.file("b")));
}

// The run folder's own files never write through a link planted in it (a shared or reused folder
// must not let anyone overwrite another file), and its subfolders must be real folders.
TEST(RunCache, LinksPlantedInTheRunFolderAreNotWrittenThrough) {
  namespace fs = std::filesystem;
  test::TempDir dir;
  const RunOptions o = in_folder(dir);
  ASSERT_TRUE(run_pipeline(make(dir), o).ok);
  test::write_bytes(dir.file("victim.txt"), "KEEP");
  std::size_t planted = 0;
  for (const char* sub : {"stages", "previews"}) {
    for (const auto& e : fs::directory_iterator(o.workdir / sub)) {
      fs::remove(e.path());
      fs::create_symlink(dir.file("victim.txt"), e.path());
      ++planted;
    }
  }
  ASSERT_GT(planted, 3u);
  RunOptions again = o;
  again.reuse = false;
  ASSERT_TRUE(run_pipeline(make(dir), again).ok);
  EXPECT_EQ(test::read_bytes(dir.file("victim.txt")), "KEEP");
  fs::remove_all(o.workdir / "previews");
  fs::create_directory_symlink(dir.path(), o.workdir / "previews");
  bool refused = false;
  try {
    refused = !run_pipeline(make(dir), again).ok;
  } catch (const Error&) {
    refused = true;
  }
  EXPECT_TRUE(refused);
}
