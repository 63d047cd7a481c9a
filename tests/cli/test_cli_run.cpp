// `cloudforge run` as a process: killed mid-run then resumed, interrupted with Ctrl-C, events file.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cloudforge/pipeline/events.hpp"
#include "support/test_support.hpp"

extern char** environ;

using namespace cloudforge;
using nlohmann::json;
namespace run_events = cloudforge::pipeline::events;

namespace {

pid_t spawn_cli(std::vector<std::string> args, const std::string& log) {
  args.insert(args.begin(), CLOUDFORGE_CLI_PATH);
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  pid_t pid = -1;
  EXPECT_EQ(posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&actions);
  return pid;
}

int wait_exit(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

std::vector<json> events_in(const std::string& path) {
  std::vector<json> events;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    const json e = json::parse(line, nullptr, false);
    if (!e.is_discarded()) events.push_back(e);
  }
  return events;
}

// Waits (up to 30 s) until the event log holds `kind` for `stage`.
bool wait_for_event(const std::string& log, std::string_view kind, const std::string& stage) {
  for (int i = 0; i < 3000; ++i) {
    for (const json& e : events_in(log)) {
      if (run_events::is(e, kind) && e.value("stage", "") == stage) return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

std::string status_of(const std::vector<json>& events, const std::string& stage) {
  for (const json& e : events) {
    if (run_events::is(e, run_events::kStageFinished) && e["stage"] == stage) return e["status"];
  }
  return "none";
}

std::string write_pipeline(const test::TempDir& dir) {
  const std::string path = dir.file("p.json");
  std::ofstream(path) << R"([
    {"type": "synth.range_scan", "tag": "scan", "width": 64, "height": 48},
    {"type": "writers.pcd", "tag": "early", "filename": "${out}/a.pcd"},
    {"type": "filters.delay", "tag": "late", "seconds": 30},
    {"type": "writers.pcd", "tag": "final", "filename": "${out}/b.pcd"}
  ])";
  return path;
}

}  // namespace

TEST(CliRun, KilledRunResumesWithOnlyTheUnfinishedStages) {
  test::TempDir dir;
  const std::string p = write_pipeline(dir);
  const std::string out = "out=" + dir.path().string(), work = dir.file("run");
  const pid_t pid = spawn_cli({"run", p, "--var", out, "--workdir", work, "-q"}, dir.file("log1"));
  ASSERT_TRUE(wait_for_event(work + "/events.jsonl", run_events::kStageStarted, "late"));
  ::kill(pid, SIGKILL);  // a crash: no chance to clean up
  EXPECT_EQ(wait_exit(pid), 128 + SIGKILL);
  EXPECT_TRUE(std::filesystem::exists(dir.file("a.pcd")));
  EXPECT_FALSE(std::filesystem::exists(dir.file("b.pcd")));

  const pid_t again = spawn_cli(
      {"run", p, "--var", out, "--workdir", work, "--resume", "-q", "--set", "late.seconds=0"},
      dir.file("log2"));
  ASSERT_EQ(wait_exit(again), 0) << test::read_bytes(dir.file("log2"));
  const auto events = events_in(work + "/events.jsonl");
  EXPECT_EQ(status_of(events, "scan"), "cached");
  EXPECT_EQ(status_of(events, "early"), "cached");
  EXPECT_EQ(status_of(events, "late"), "done");
  EXPECT_EQ(status_of(events, "final"), "done");
  int started = 0;
  for (const json& e : events)
    started += run_events::is(e, run_events::kStageStarted) && e["stage"] != "early";
  EXPECT_EQ(started, 2) << "only late and final may run again";

  // The resumed result equals an uninterrupted run's.
  test::TempDir fresh;
  const pid_t clean = spawn_cli(
      {"run", p, "--var", "out=" + fresh.path().string(), "-q", "--set", "late.seconds=0"},
      fresh.file("log"));
  ASSERT_EQ(wait_exit(clean), 0);
  EXPECT_EQ(test::read_bytes(dir.file("b.pcd")), test::read_bytes(fresh.file("b.pcd")));
}

// Ctrl-C and SIGTERM (issue 11 #7: it exited 130 too) stop a run cleanly with 128 + signal.
TEST(CliRun, SignalsStopCleanlyWith128PlusTheSignal) {
  for (const int sig : {SIGINT, SIGTERM}) {
    SCOPED_TRACE(sig);
    test::TempDir dir;
    const std::string p = write_pipeline(dir);
    const std::string events = dir.file("events.jsonl");
    const pid_t pid = spawn_cli(
        {"run", p, "--var", "out=" + dir.path().string(), "--events", events}, dir.file("log"));
    ASSERT_TRUE(wait_for_event(events, run_events::kStageStarted, "late"));
    ::kill(pid, sig);
    EXPECT_EQ(wait_exit(pid), 128 + sig) << test::read_bytes(dir.file("log"));
    EXPECT_FALSE(std::filesystem::exists(dir.file("b.pcd")));
    for (const auto& entry : std::filesystem::directory_iterator(dir.path())) {
      EXPECT_EQ(entry.path().filename().string().find(".tmp-"), std::string::npos) << entry.path();
    }
    const auto log = events_in(events);
    ASSERT_FALSE(log.empty());
    EXPECT_TRUE(run_events::is(log.back(), run_events::kPipelineFinished));
    EXPECT_EQ(log.back()["status"], "cancelled");
  }
}

TEST(CliRun, ValidateReportsEveryProblemAndRunsNothing) {
  test::TempDir dir;
  const std::string p = dir.file("bad.json");
  std::ofstream(p)
      << R"([{"type": "synth.range_scan", "widht": 10}, {"type": "writers.pcd", "filename": ")" +
             dir.file("never.pcd") + R"(", "encoding": "zip"}])";
  const std::string log = dir.file("log");
  EXPECT_EQ(wait_exit(spawn_cli({"run", p}, log)), 1);
  const std::string text = test::read_bytes(log);
  EXPECT_NE(text.find("pipeline[0].widht: unknown parameter 'widht' for synth.range_scan (did you "
                      "mean 'width'?)"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("pipeline[1].encoding"), std::string::npos) << text;
  EXPECT_FALSE(std::filesystem::exists(dir.file("never.pcd")));
  EXPECT_EQ(wait_exit(spawn_cli({"validate", p}, log)), 1);
  EXPECT_EQ(wait_exit(spawn_cli({"stages", "filters.delay"}, log)), 0);
  EXPECT_NE(test::read_bytes(log).find("seconds"), std::string::npos);
}
