// `cloudforge run`'s progress view as a user sees it: bars redrawn in place on a terminal (a
// pseudo-terminal here), plain lines in a file, nothing with -q.
#include <fcntl.h>
#include <spawn.h>
#include <sys/ioctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>

#include <gtest/gtest.h>

#include "cli/cli_runner.hpp"
#include "support/test_support.hpp"

extern char** environ;

using namespace cloudforge;
using test::run_cli;

namespace {

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// Two delays side by side: two bars at once with --jobs 2.
std::string write_pipeline(const test::TempDir& dir) {
  const std::string path = dir.file("p.json");
  std::ofstream(path) << R"([
    {"type": "synth.range_scan", "tag": "scan", "width": 32, "height": 24},
    {"type": "filters.delay", "tag": "left", "seconds": 1, "inputs": "scan"},
    {"type": "filters.delay", "tag": "right", "seconds": 1, "inputs": "scan"},
    {"type": "filters.merge", "tag": "both", "inputs": ["left", "right"]},
    {"type": "writers.pcd", "tag": "out", "filename": ")" +
                             dir.file("out.pcd") + R"("}])";
  return path;
}

// Runs cloudforge with stderr on a pseudo-terminal 100 columns wide; returns what it drew.
std::string run_on_a_terminal(std::vector<std::string> args, const std::string& stdout_file) {
  const int master = ::posix_openpt(O_RDWR | O_NOCTTY);
  EXPECT_GE(master, 0);
  EXPECT_EQ(::grantpt(master), 0);
  EXPECT_EQ(::unlockpt(master), 0);
  winsize size{};
  size.ws_col = 100;
  size.ws_row = 30;
  ::ioctl(master, TIOCSWINSZ, &size);
  const std::string slave = ::ptsname(master);
  args.insert(args.begin(), CLOUDFORGE_CLI_PATH);
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, stdout_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  posix_spawn_file_actions_addopen(&actions, 2, slave.c_str(), O_RDWR | O_NOCTTY, 0);
  // A terminal that understands the cursor moves, whatever this test's TERM is.
  std::vector<std::string> env_text = {"TERM=xterm"};
  for (char** e = environ; *e; ++e)
    if (std::string(*e).rfind("TERM=", 0) != 0) env_text.emplace_back(*e);
  std::vector<char*> env;
  for (auto& e : env_text) env.push_back(e.data());
  env.push_back(nullptr);
  pid_t pid = -1;
  EXPECT_EQ(posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), env.data()), 0);
  posix_spawn_file_actions_destroy(&actions);
  std::string drawn;
  char buf[4096];
  // Read while it runs (a full terminal buffer would block it); EIO once it has exited.
  for (ssize_t n; (n = ::read(master, buf, sizeof(buf))) > 0;) drawn.append(buf, std::size_t(n));
  int status = 0;
  ::waitpid(pid, &status, 0);
  ::close(master);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << drawn;
  return drawn;
}

}  // namespace

TEST(CliRunProgress, OnATerminalBarsAreRedrawnInPlace) {
  test::TempDir dir;
  const std::string drawn =
      run_on_a_terminal({"run", write_pipeline(dir), "--jobs", "2"}, dir.file("table"));
  EXPECT_TRUE(has(drawn, "\033[2A")) << "a block of two bars redrawn: " << drawn;
  EXPECT_TRUE(has(drawn, "] ")) << drawn;
  EXPECT_TRUE(has(drawn, "left")) << drawn;
  EXPECT_TRUE(has(drawn, "s left")) << "an estimate of the time left: " << drawn;
  // Each stage leaves its final line; the last thing on the screen is the last stage's.
  EXPECT_TRUE(has(drawn, "  done      left (")) << drawn;
  const std::size_t last = drawn.rfind("  done      out (");
  ASSERT_NE(last, std::string::npos) << drawn;
  EXPECT_EQ(drawn.find('%', last), std::string::npos) << "no bar left after the run: " << drawn;
  EXPECT_TRUE(has(test::read_bytes(dir.file("table")), "total ")) << "the table stays on stdout";
}

TEST(CliRunProgress, InAFilePlainLinesUnlessForced) {
  test::TempDir dir;
  const std::string p = write_pipeline(dir);
  auto r = run_cli("run " + p + " --jobs 2");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(has(r.err, "\033")) << r.err;
  EXPECT_TRUE(has(r.err, "  done      left (")) << r.err;
  r = run_cli("run " + p + " --jobs 2 --progress always");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(has(r.err, "\033[J")) << r.err;
  EXPECT_TRUE(has(r.err, "  done      left (")) << r.err;
  r = run_cli("-q run " + p + " --progress always");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_NE(run_cli("run " + p + " --progress sometimes").code, 0);
}
