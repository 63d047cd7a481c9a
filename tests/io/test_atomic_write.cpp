// Atomic writes against what is already at the target (issue 11 #13), temporary files removed
// on a signal (#7), encodings a format cannot store and notes about what it drops.
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/io/io.hpp"
#include "cloudforge/io/temporary_files.hpp"
#include "io/atomic_file.hpp"
#include "support/test_support.hpp"

using namespace cloudforge;
namespace fs = std::filesystem;

namespace {

PointCloud small_cloud() {
  PointCloud c;
  c.points = {{0, 0, 0}, {1, 2, 3}};
  c.set_unorganized();
  return c;
}

mode_t mode_of(const std::string& path) {
  struct stat st {};
  EXPECT_EQ(::stat(path.c_str(), &st), 0);
  return st.st_mode & 07777;
}

std::size_t entries(const fs::path& dir) {
  return static_cast<std::size_t>(std::distance(fs::directory_iterator(dir), {}));
}

}  // namespace

TEST(AtomicWrite, KeepsTheTargetsMode) {
  test::TempDir dir;
  const std::string out = dir.file("c.pcd");
  write_point_cloud(out, small_cloud());
  ASSERT_EQ(::chmod(out.c_str(), 0640), 0);
  write_point_cloud(out, small_cloud());
  EXPECT_EQ(mode_of(out), 0640u);
}

TEST(AtomicWrite, RefusesAReadOnlyTargetUnlessForced) {
  test::TempDir dir;
  const std::string out = dir.file("c.ply");
  test::write_bytes(out, "keep me");
  ASSERT_EQ(::chmod(out.c_str(), 0444), 0);
  try {
    write_point_cloud(out, small_cloud());
    ADD_FAILURE() << "no error";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("read-only"), std::string::npos) << e.what();
  }
  EXPECT_EQ(test::read_bytes(out), "keep me");
  EXPECT_EQ(entries(dir.path()), 1u);  // no temporary file left
  write_point_cloud(out, small_cloud(), {.force = true});
  EXPECT_EQ(read_point_cloud(out).size(), 2u);
  EXPECT_EQ(mode_of(out), 0444u);  // still read-only: forced, not loosened
}

TEST(AtomicWrite, FollowsASymlinkAndKeepsIt) {
  test::TempDir dir;
  fs::create_directory(dir.path() / "real");
  const std::string real = dir.file("real/c.xyz"), link = dir.file("link.xyz");
  test::write_bytes(real, "1 2 3\n");
  fs::create_symlink("real/c.xyz", link);
  write_point_cloud(link, small_cloud());
  EXPECT_TRUE(fs::is_symlink(link));
  EXPECT_EQ(read_point_cloud(real).size(), 2u);
  // A dangling link creates the file it names.
  fs::create_symlink("real/new.xyz", dir.file("dangling.xyz"));
  write_point_cloud(dir.file("dangling.xyz"), small_cloud());
  EXPECT_TRUE(fs::is_symlink(dir.file("dangling.xyz")));
  EXPECT_TRUE(fs::is_regular_file(dir.file("real/new.xyz")));
}

TEST(AtomicWrite, RefusesANonRegularTarget) {
  test::TempDir dir;
  const std::string fifo = dir.file("f.pcd");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_THROW(write_point_cloud(fifo, small_cloud()), IoError);
  EXPECT_TRUE(fs::is_fifo(fifo));
}

TEST(TemporaryFiles, RemovedByTheSignalCleanup) {
  test::TempDir dir;
  const std::string target = dir.file("out.pcd");
  io::detail::AtomicFile file(target);
  file.write("partial");
  ASSERT_EQ(entries(dir.path()), 1u);  // the hidden temporary file
  remove_temporary_files();
  EXPECT_EQ(entries(dir.path()), 0u);
  EXPECT_THROW(file.commit(), IoError);  // it cannot commit a removed file
  EXPECT_FALSE(fs::exists(target));
}

// A child interrupted in the middle of a write, as a SIGTERM handler calling the cleanup would.
TEST(TemporaryFiles, ChildKilledMidWriteLeavesNothing) {
  test::TempDir dir;
  const std::string target = dir.file("out.ply");
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    std::signal(SIGTERM, [](int sig) {
      remove_temporary_files();
      ::_exit(128 + sig);
    });
    io::detail::AtomicFile file(target);
    file.write("partial");
    ::raise(SIGTERM);
    ::_exit(0);  // not reached
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 143);
  EXPECT_EQ(entries(dir.path()), 0u);
}

// Issue 11 "What a user expects": an encoding the format cannot store is an error everywhere.
TEST(WriteEncoding, RejectedWhereTheFormatCannotStoreIt) {
  test::TempDir dir;
  const PointCloud c = small_cloud();
  for (const char* name : {"c.obj", "c.xyz", "c.csv"}) {
    for (Encoding e : {Encoding::Binary, Encoding::BinaryBigEndian, Encoding::Compressed}) {
      SCOPED_TRACE(std::string(name) + " " + std::string(encoding_name(e)));
      try {
        write_point_cloud(dir.file(name), c, {.encoding = e});
        ADD_FAILURE() << "accepted";
      } catch (const InvalidArgument& err) {
        EXPECT_EQ(err.option(), "encoding");
        EXPECT_NE(std::string(err.what()).find(encoding_name(e)), std::string::npos);
      }
    }
    write_point_cloud(dir.file(name), c);                                 // the default: text
    write_point_cloud(dir.file(name), c, {.encoding = Encoding::Ascii});  // explicit text
  }
  EXPECT_THROW(write_point_cloud(dir.file("c.ply"), c, {.encoding = Encoding::Compressed}),
               InvalidArgument);
  EXPECT_THROW(write_point_cloud(dir.file("c.pcd"), c, {.encoding = Encoding::BinaryBigEndian}),
               InvalidArgument);
  TriangleMesh mesh;
  mesh.vertices = c.points;
  EXPECT_THROW(write_mesh(dir.file("m.obj"), mesh, {.encoding = Encoding::Binary}),
               InvalidArgument);
  EXPECT_EQ(entries(dir.path()), 3u);  // c.obj c.xyz c.csv: the refused writes left nothing
}

// Issue 11: what a format cannot store is told, never dropped silently; OBJ has no NaN.
TEST(WriteNotes, WhatTheTargetCannotStoreIsReported) {
  test::TempDir dir;
  PointCloud c = test::random_cloud(12, 3);  // normals, colours, intensity, extras
  c.width = 4;
  c.height = 3;
  c.points[5] = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  std::vector<std::string> notes;
  const WriteOptions w{.notes = [&](const std::string& n) { notes.push_back(n); }};
  auto noted = [&](const std::string& what) {
    for (const std::string& n : notes) {
      if (n.find(what) != std::string::npos) return true;
    }
    return false;
  };
  write_point_cloud(dir.file("c.obj"), c, w);
  EXPECT_TRUE(noted("intensity")) << ::testing::PrintToString(notes);
  EXPECT_TRUE(noted("organized")) << ::testing::PrintToString(notes);
  EXPECT_TRUE(noted("1 points with NaN")) << ::testing::PrintToString(notes);
  EXPECT_EQ(test::read_bytes(dir.file("c.obj")).find("nan"), std::string::npos);
  EXPECT_EQ(read_point_cloud(dir.file("c.obj")).size(), 11u);
  notes.clear();
  write_point_cloud(dir.file("c.ply"), c, w);
  EXPECT_TRUE(noted("organized")) << ::testing::PrintToString(notes);
  notes.clear();
  write_point_cloud(dir.file("c.pcd"), c, w);
  EXPECT_TRUE(notes.empty()) << ::testing::PrintToString(notes);  // PCD stores everything
}
