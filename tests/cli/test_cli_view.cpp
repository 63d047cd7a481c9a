// `cloudforge view` as a process: Ctrl-C ends it even while a client keeps a connection busy;
// a --color field no layer has is one error line before any URL.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "cli/cli_runner.hpp"
#include "cloudforge/io/io.hpp"
#include "support/test_support.hpp"
#include "viewer/server_fixture.hpp"

namespace cloudforge {
namespace {

// Starts `cloudforge view FILE --port 0` and returns its pid and the port from the URL it prints.
std::pair<pid_t, int> start_view(const std::string& file) {
  int out[2];
  if (::pipe(out) != 0) return {-1, 0};
  const pid_t child = ::fork();
  if (child == 0) {
    ::dup2(out[1], STDOUT_FILENO);
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, STDERR_FILENO);
    ::close(out[0]);
    ::execl(CLOUDFORGE_CLI_PATH, "cloudforge", "view", file.c_str(), "--port", "0",
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ::close(out[1]);
  std::string line;
  char c;
  while (::read(out[0], &c, 1) == 1 && c != '\n') line += c;
  ::close(out[0]);
  const std::size_t colon = line.rfind(':');
  if (colon == std::string::npos) return {child, 0};
  return {child, std::atoi(line.c_str() + colon + 1)};
}

// Waits up to `limit` for `pid` to exit; its wait status, or -1 when it is still running.
int wait_for_exit(pid_t pid, std::chrono::seconds limit) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  int status = 0;
  while (std::chrono::steady_clock::now() < deadline) {
    if (::waitpid(pid, &status, WNOHANG) == pid) return status;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return -1;
}

// Issue 11 review: a client sending a header line every few hundred milliseconds kept its worker
// (and so `stop()`) busy; one Ctrl-C did not end the viewer while it went on.
TEST(CliView, InterruptEndsTheViewerWhileAClientDripsHeaders) {
  test::TempDir dir;
  std::ofstream(dir.file("tri.obj")) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  const auto [pid, port] = start_view(dir.file("tri.obj"));
  ASSERT_GT(pid, 0);
  ASSERT_GT(port, 0) << "no URL printed";
  const int fd = viewer::connect_loopback(port);
  ASSERT_GE(fd, 0);
  std::atomic<bool> done{false};
  std::thread drip([&] {
    viewer::send_all(fd, "GET /api/layers HTTP/1.1\r\nHost: 127.0.0.1\r\n");
    for (int i = 0; i < 300 && !done; ++i) {  // at most a minute
      if (!viewer::send_all(fd, "X-Drip: " + std::to_string(i) + "\r\n")) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  ::kill(pid, SIGINT);
  const int status = wait_for_exit(pid, std::chrono::seconds(30));
  done = true;
  drip.join();
  ::close(fd);
  if (status == -1) {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, nullptr, 0);
    FAIL() << "the viewer was still running 30 s after SIGINT";
  }
  EXPECT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

// Two clouds, one labelled: a name neither has is refused, listing each layer's fields; the
// server never starts (no URL), so the test cannot hang on it.
TEST(CliView, AnUnknownColorFieldIsOneErrorListingTheFields) {
  test::TempDir dir;
  PointCloud labelled;
  labelled.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  labelled.set_unorganized();
  labelled.extra.add("cluster_id", ScalarType::Int32, 1, 3);
  write_point_cloud(dir.file("labelled.pcd"), labelled);
  PointCloud plain = labelled;
  plain.extra.clear();
  write_point_cloud(dir.file("plain.pcd"), plain);
  const std::string files = dir.file("labelled.pcd") + " " + dir.file("plain.pcd");
  auto r = test::run_cli("view " + files + " --color cluster_idd");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_EQ(r.out.find("http://"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("--color"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("no field 'cluster_idd'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("labelled.pcd: cluster_id"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("plain.pcd: no fields"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  r = test::run_cli("view " + files + " --color field:");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("needs a field name"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace cloudforge
