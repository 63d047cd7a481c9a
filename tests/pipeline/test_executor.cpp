// The executor: DAG shapes (diamonds, merges, several writers), events, failures, determinism.
#include <gtest/gtest.h>

#include <mutex>

#include "cloudforge/core/parallel.hpp"
#include "cloudforge/io/pcd/pcd.hpp"
#include "cloudforge/pipeline/events.hpp"
#include "cloudforge/pipeline/executor.hpp"
#include "pipeline/recorded_events.hpp"
#include "support/test_support.hpp"

using namespace cloudforge;
using namespace cloudforge::pipeline;
using nlohmann::json;

namespace {

using Recorded = test::RecordedEvents;

Pipeline make(const std::string& text, const PipelineOverrides& o = {}) {
  return parse_pipeline(text, "t.json", StageRegistry::builtin(), o);
}

PipelineOverrides dir_var(const test::TempDir& dir) {
  PipelineOverrides o;
  o.variables = {{"d", dir.path().string()}};
  return o;
}

const char* kDiamond = R"([
  {"type": "synth.range_scan", "tag": "scan", "width": 32, "height": 24},
  {"type": "filters.delay", "tag": "left", "seconds": 0.05, "inputs": "scan"},
  {"type": "filters.transform", "tag": "right", "inputs": "scan",
   "matrix": [1,0,0,5, 0,1,0,0, 0,0,1,0, 0,0,0,1]},
  {"type": "filters.merge", "tag": "both", "inputs": ["left", "right"]},
  {"type": "writers.pcd", "tag": "w1", "filename": "${d}/a.pcd"},
  {"type": "writers.ply", "tag": "w2", "inputs": "both", "filename": "${d}/b.ply"}
])";

}  // namespace

TEST(PipelineExecutor, DiamondWithTwoWritersRunsEveryStageOnce) {
  test::TempDir dir;
  Recorded rec;
  RunOptions o;
  o.sinks = {rec.sink()};
  const RunReport r = run_pipeline(make(kDiamond, dir_var(dir)), o);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(rec.of_kind(events::kStageStarted).size(), 6u);
  EXPECT_EQ(rec.of_kind(events::kStageFinished).size(), 6u);
  const PointCloud merged = read_pcd(dir.file("a.pcd"));
  EXPECT_EQ(merged.size(), 2u * 32 * 24);
  // The right branch moved its copy 5 m along x: the two halves differ by exactly that.
  const std::size_t half = 32 * 24;
  for (std::size_t i = 0; i < half; ++i) {
    if (!merged.points[i].allFinite()) continue;
    EXPECT_NEAR(merged.points[half + i].x() - merged.points[i].x(), 5.0f, 1e-5f);
  }
  EXPECT_TRUE(std::filesystem::exists(dir.file("b.ply")));
  for (const StageReport& s : r.stages) {
    EXPECT_EQ(s.status, StageStatus::Done) << s.tag;
    EXPECT_GE(s.wall_seconds, 0.0);
    EXPECT_GT(s.peak_rss_mb, 0.0);
  }
  EXPECT_EQ(r.stages[3].summary["points"], 2 * 32 * 24);
}

TEST(PipelineExecutor, EventsComeInALegalOrder) {
  test::TempDir dir;
  Recorded rec;
  RunOptions o;
  o.sinks = {rec.sink()};
  o.workdir = dir.path() / "run";
  ASSERT_TRUE(run_pipeline(make(kDiamond, dir_var(dir)), o).ok);
  ASSERT_FALSE(rec.events.empty());
  EXPECT_TRUE(events::is(rec.events.front(), events::kPipelineStarted));
  EXPECT_EQ(rec.events.front()["stages"].size(), 6u);
  EXPECT_TRUE(events::is(rec.events.back(), events::kPipelineFinished));
  EXPECT_EQ(rec.events.back()["status"], "ok");
  std::map<std::string, int> state;  // 0 waiting, 1 started, 2 finished
  double last_time = 0;
  for (const json& e : rec.events) {
    EXPECT_GE(e["time"].get<double>(), last_time);
    last_time = e["time"].get<double>();
    const std::string_view kind = events::name_of(e);
    if (kind == events::kStageStarted) {
      EXPECT_EQ(state[e["stage"]]++, 0);
    }
    if (kind == events::kProgress) {
      EXPECT_EQ(state[e["stage"]], 1);
    }
    if (kind == events::kStageFinished) {
      EXPECT_EQ(state[e["stage"]]++, 1);
      EXPECT_TRUE(std::filesystem::exists(e["preview"].get<std::string>())) << e.dump();
    }
  }
  EXPECT_FALSE(rec.of_kind(events::kProgress).empty());  // the delay stage reports progress
}

TEST(PipelineExecutor, FailureStopsDownstreamAndIsReported) {
  test::TempDir dir;
  Recorded rec;
  RunOptions o;
  o.sinks = {rec.sink()};
  const std::string text =
      R"(["${d}/missing.pcd", {"type": "filters.delay", "seconds": 0}, "${d}/out.ply"])";
  const RunReport r = run_pipeline(make(text, dir_var(dir)), o);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("missing.pcd: no such file"), std::string::npos) << r.error;
  EXPECT_EQ(r.stages[0].status, StageStatus::Failed);
  EXPECT_EQ(r.stages[2].status, StageStatus::NotRun);
  EXPECT_FALSE(std::filesystem::exists(dir.file("out.ply")));
  EXPECT_EQ(rec.of_kind(events::kError), std::vector<std::string>{"readers.pcd"});
  EXPECT_EQ(rec.events.back()["status"], "failed");
}

TEST(PipelineExecutor, CancellationStopsCleanly) {
  test::TempDir dir;
  std::atomic<bool> cancel{true};
  RunOptions o;
  o.cancel = &cancel;
  const RunReport r = run_pipeline(make(kDiamond, dir_var(dir)), o);
  EXPECT_TRUE(r.cancelled);
  EXPECT_FALSE(r.ok);
  EXPECT_FALSE(std::filesystem::exists(dir.file("a.pcd")));
}

TEST(PipelineExecutor, OutputsDoNotDependOnThreadsOrJobs) {
  test::TempDir a, b;
  set_thread_limit(1);
  RunOptions serial;
  serial.jobs = 1;
  ASSERT_TRUE(run_pipeline(make(kDiamond, dir_var(a)), serial).ok);
  set_thread_limit(0);
  RunOptions wide;
  wide.jobs = 4;
  ASSERT_TRUE(run_pipeline(make(kDiamond, dir_var(b)), wide).ok);
  EXPECT_EQ(test::read_bytes(a.file("a.pcd")), test::read_bytes(b.file("a.pcd")));
  EXPECT_EQ(test::read_bytes(a.file("b.ply")), test::read_bytes(b.file("b.ply")));
}

TEST(PipelineExecutor, ResumeSkipsUnchangedStagesAndReusesSavedOutputs) {
  test::TempDir dir;
  const std::string text = R"([
    {"type": "synth.range_scan", "tag": "scan", "width": 40, "height": 30},
    {"type": "filters.delay", "tag": "slow", "seconds": 0},
    {"type": "writers.pcd", "tag": "w1", "filename": "${d}/a.pcd"},
    {"type": "filters.delay", "tag": "late", "seconds": 0},
    {"type": "writers.pcd", "tag": "w2", "filename": "${d}/b.pcd"}])";
  RunOptions o;
  o.workdir = dir.path() / "run";
  o.keep_intermediate = true;
  ASSERT_TRUE(run_pipeline(make(text, dir_var(dir)), o).ok);
  const std::string first = test::read_bytes(dir.file("b.pcd"));

  // Unchanged: nothing runs again.
  o.reuse = true;  // the default, said for the reader
  RunReport r = run_pipeline(make(text, dir_var(dir)), o);
  ASSERT_TRUE(r.ok) << r.error;
  for (const StageReport& s : r.stages) EXPECT_EQ(s.status, StageStatus::Cached) << s.tag;

  // A changed late parameter: only the stages after it run; upstream outputs are loaded.
  PipelineOverrides changed = dir_var(dir);
  changed.set = {{"late.seconds", "0.01"}};
  r = run_pipeline(make(text, changed), o);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.stages[0].status, StageStatus::Cached);
  EXPECT_EQ(r.stages[1].status, StageStatus::Cached);
  EXPECT_EQ(r.stages[2].status, StageStatus::Cached);
  EXPECT_EQ(r.stages[3].status, StageStatus::Done);
  EXPECT_EQ(r.stages[4].status, StageStatus::Done);
  EXPECT_EQ(test::read_bytes(dir.file("b.pcd")), first);
}
