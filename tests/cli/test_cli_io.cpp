// The CLI's file handling (issue 11): signals during a write, encoding flags per format,
// read-only targets and --force, notes about what a format drops, non-regular inputs, descriptor
// PCDs in `info`.
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/cli_runner.hpp"
#include "cloudforge/io/pcd/pcd.hpp"
#include "support/test_support.hpp"

using namespace cloudforge;
namespace fs = std::filesystem;

namespace {

using Result = test::CliResult;
using test::run_cli;

bool has_temporary(const fs::path& dir) {
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().filename().string().find(".tmp-") != std::string::npos) return true;
  }
  return false;
}

// Starts `cloudforge convert in out`, sends `sig` once its temporary output exists, and returns
// the exit code; -1 when the conversion finished before the signal could stop it.
int convert_and_signal(const std::string& in, const std::string& out, int sig) {
  const pid_t child = ::fork();
  if (child == 0) {
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, STDOUT_FILENO);
    ::dup2(null, STDERR_FILENO);
    ::execl(CLOUDFORGE_CLI_PATH, "cloudforge", "convert", in.c_str(), out.c_str(), "--ascii",
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  const fs::path dir = fs::path(out).parent_path();
  int status = 0;
  for (;;) {
    if (::waitpid(child, &status, WNOHANG) == child) return -1;  // done before we could signal
    if (has_temporary(dir)) break;
    ::usleep(500);
  }
  ::kill(child, sig);
  ::waitpid(child, &status, 0);
  if (!WIFEXITED(status)) return 1000 + WTERMSIG(status);      // killed: no handler ran
  return WEXITSTATUS(status) == 0 ? -1 : WEXITSTATUS(status);  // 0: it finished first
}

}  // namespace

// Issue 11 #7: Ctrl-C or SIGTERM during convert removes the temporary file, exits 130 / 143.
TEST(CliIo, SignalDuringConvertRemovesTheTemporaryFile) {
  test::TempDir dir;
  const std::string in = dir.file("big.pcd");
  for (const int sig : {SIGTERM, SIGINT, SIGHUP}) {
    SCOPED_TRACE(sig);
    int code = -1;
    // A conversion that outruns the poll is retried on a bigger input (no timing assumption).
    for (std::size_t n = 1'000'000; code < 0 && n <= 16'000'000; n *= 4) {
      PointCloud cloud = test::random_cloud(n, 7, false);
      write_pcd(in, cloud);
      const std::string out = dir.file("out.pcd");
      code = convert_and_signal(in, out, sig);
      fs::remove(out);
    }
    ASSERT_GE(code, 0) << "every conversion finished before it could be interrupted";
    EXPECT_EQ(code, 128 + sig);
    EXPECT_FALSE(has_temporary(dir.path()));
  }
}

// Issue 11: an encoding flag the output format cannot store is an error naming the flag,
// before the input is read.
TEST(CliIo, EncodingFlagThatDoesNotApplyIsAnError) {
  test::TempDir dir;
  const std::string in = dir.file("in.pcd");
  write_pcd(in, test::random_cloud(10, 1, false));
  Result r = run_cli("convert " + in + " " + dir.file("o.obj") + " --binary");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("--binary"), std::string::npos) << r.err;
  r = run_cli("convert " + in + " " + dir.file("o.ply") + " --compressed");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("--compressed"), std::string::npos) << r.err;
  r = run_cli("convert " + in + " " + dir.file("o.pcd") + " --big-endian");
  EXPECT_NE(r.err.find("--big-endian"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir.file("o.obj")) || fs::exists(dir.file("o.ply")));
  EXPECT_EQ(run_cli("convert " + in + " " + dir.file("o.xyz") + " --ascii").code, 0);
}

// Issue 11 #13: a read-only target is kept unless --force.
TEST(CliIo, ReadOnlyTargetNeedsForce) {
  test::TempDir dir;
  const std::string in = dir.file("in.pcd"), out = dir.file("out.ply");
  write_pcd(in, test::random_cloud(10, 1, false));
  test::write_bytes(out, "old");
  ASSERT_EQ(::chmod(out.c_str(), 0440), 0);
  Result r = run_cli("convert " + in + " " + out);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("read-only"), std::string::npos) << r.err;
  EXPECT_EQ(test::read_bytes(out), "old");
  r = run_cli("convert " + in + " " + out + " --force");
  EXPECT_EQ(r.code, 0) << r.err;
  struct stat st {};
  ASSERT_EQ(::stat(out.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 0440u);
}

// Issue 11: what the output cannot hold is a note on stderr, not a silent loss.
TEST(CliIo, ConvertNotesWhatTheTargetCannotStore) {
  test::TempDir dir;
  const std::string in = dir.file("in.pcd");
  PointCloud cloud = test::random_cloud(12, 2);
  cloud.width = 4;
  cloud.height = 3;
  write_pcd(in, cloud);
  Result r = run_cli("convert " + in + " " + dir.file("o.obj"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("note: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("intensity"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("organized"), std::string::npos) << r.err;
  r = run_cli("convert " + in + " " + dir.file("o.obj") + " -q");
  EXPECT_EQ(r.err, "");
}

// Issue 11 #15 / #20: FIFOs and folders are refused with a clear message, without hanging.
TEST(CliIo, InfoRefusesNonRegularFiles) {
  test::TempDir dir;
  const std::string fifo = dir.file("fifo.pcd");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  Result r = run_cli("info " + fifo);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("FIFO"), std::string::npos) << r.err;
  fs::create_directory(dir.path() / "dir.pcd");
  r = run_cli("info " + dir.file("dir.pcd"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("is a directory"), std::string::npos) << r.err;
  r = run_cli("convert " + fifo + " " + dir.file("o.ply"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("FIFO"), std::string::npos) << r.err;
  // `view` says what `info` says (it said "no such file"), before any server starts.
  r = run_cli("view " + dir.file("dir.pcd"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("is a directory"), std::string::npos) << r.err;
  r = run_cli("view " + fifo);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("FIFO"), std::string::npos) << r.err;
}

// Issue 11: `info` describes a descriptor PCD (FPFH output: only `fpfh` fields) as PCL reads it.
TEST(CliIo, InfoDescribesAPcdWithoutXyz) {
  test::TempDir dir;
  const std::string path = dir.file("fpfh.pcd");
  std::string text =
      "# .PCD v0.7\nVERSION 0.7\nFIELDS fpfh\nSIZE 4\nTYPE F\nCOUNT 33\nWIDTH 2\n"
      "HEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n";
  for (int row = 0; row < 2; ++row) {
    for (int i = 0; i < 33; ++i) text += std::to_string(i + row) + (i < 32 ? " " : "\n");
  }
  test::write_bytes(path, text);
  Result r = run_cli("info --json " + path);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j[0]["points"], 2);
  EXPECT_EQ(j[0]["positions"], false);
  EXPECT_EQ(j[0]["fields"][0]["name"], "fpfh");
  EXPECT_EQ(j[0]["fields"][0]["count"], 33);
  r = run_cli("info " + path);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("positions  none"), std::string::npos) << r.out;
  // Reading it as a cloud elsewhere still needs x y z.
  r = run_cli("convert " + path + " " + dir.file("o.ply"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("fpfh.pcd:3: the header has no x y z"), std::string::npos) << r.err;
}

// Issue 11 #6: a PCD renamed .obj is an error, not an empty mesh.
TEST(CliIo, NonObjFileNamedObjIsAnError) {
  test::TempDir dir;
  const std::string pcd = dir.file("in.pcd");
  write_pcd(pcd, test::random_cloud(5, 1, false), {.encoding = Encoding::Ascii});
  fs::copy_file(pcd, dir.file("fake.obj"));
  const Result r = run_cli("info " + dir.file("fake.obj"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("not an OBJ file"), std::string::npos) << r.err;
}
