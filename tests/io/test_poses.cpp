// Pose files: JSON and 4x4 text round trip bit for bit; every malformed file gives an IoError
// naming its line and what was expected; writers refuse what they cannot store.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/io/poses.hpp"
#include "support/test_support.hpp"

namespace cloudforge {
namespace {

std::vector<ScanPose> some_poses() {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<ScanPose> poses;
  for (const char* name : {"scan_000.pcd", "dir/with space.ply", "quote\"and\\slash", "ü.xyz"}) {
    ScanPose p{name, Eigen::Isometry3d::Identity()};
    p.pose.linear() = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().matrix();
    p.pose.translation() = Eigen::Vector3d(u(rng), 1e5 * u(rng), 1e-7 * u(rng));
    poses.push_back(p);
  }
  return poses;
}

void expect_same(const std::vector<ScanPose>& a, const std::vector<ScanPose>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].scan, b[i].scan);
    EXPECT_EQ(a[i].pose.matrix(), b[i].pose.matrix()) << i;  // bit for bit
  }
}

// Runs `read` on a file holding `text` and checks the IoError's line and message.
template <typename Read>
void expect_error(Read read, const std::string& text, std::uint64_t line,
                  const std::string& fragment) {
  test::TempDir dir;
  const std::string path = dir.file("poses");
  test::write_bytes(path, text);
  try {
    read(path);
    ADD_FAILURE() << "no error for:\n" << text;
  } catch (const IoError& e) {
    EXPECT_EQ(e.position_kind(), PositionKind::Line) << e.what();
    EXPECT_EQ(e.position(), line) << e.what();
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

TEST(PoseFiles, JsonRoundTripsBitForBit) {
  test::TempDir dir;
  const auto poses = some_poses();
  write_pose_json(dir.file("p.json"), poses);
  expect_same(read_pose_json(dir.file("p.json")), poses);
  write_pose_json(dir.file("empty.json"), {});
  EXPECT_TRUE(read_pose_json(dir.file("empty.json")).empty());
}

TEST(PoseFiles, TextRoundTripsBitForBitWithAndWithoutNames) {
  test::TempDir dir;
  auto poses = some_poses();
  poses[2].scan = "quote\"and\\slash";
  write_pose_text(dir.file("p.txt"), poses);
  expect_same(read_pose_text(dir.file("p.txt")), poses);
  for (auto& p : poses) p.scan.clear();
  write_pose_text(dir.file("bare.txt"), poses);
  expect_same(read_pose_text(dir.file("bare.txt")), poses);
}

TEST(PoseFiles, TextReadsCommentsBlankLinesAndOtherToolsLayout) {
  const auto poses = [](const std::string& path) { return read_pose_text(path); };
  test::TempDir dir;
  test::write_bytes(dir.file("p.txt"),
                    "# from another tool\n\nscan a.pcd\n1 0 0 1.5\n0 1 0 0\n\t0 0 1 -2  \n0 0 0 1\n"
                    "\n0 -1 0 0\n1 0 0 0\n0 0 1 0\n0 0 0 1\r\n");
  const auto read = poses(dir.file("p.txt"));
  ASSERT_EQ(read.size(), 2u);
  EXPECT_EQ(read[0].scan, "a.pcd");
  EXPECT_EQ(read[0].pose.translation(), Eigen::Vector3d(1.5, 0, -2));
  EXPECT_EQ(read[1].scan, "");
  EXPECT_EQ(read[1].pose.linear()(0, 1), -1);
}

constexpr const char* kRow = "\"matrix\": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]";

TEST(PoseFiles, MalformedJsonNamesTheLine) {
  auto read = [](const std::string& p) { return read_pose_json(p); };
  const std::string head = "{\n  \"poses\": [\n    {\"scan\": \"a\", ";
  expect_error(read, head + kRow + "},\n    {\"scan\": \"b\", \"matrix\": [1, 0, 0, 0x]}\n]}", 4,
               "not valid JSON");
  expect_error(read,
               head + kRow + "},\n    {\"scan\": \"b\",\n \"matrix\": [1, 0, 0, 0, 0, 1]}\n]}", 5,
               "16 numbers");
  expect_error(read,
               head + kRow +
                   "},\n    {\"scan\": \"b\", \"matrix\": [2, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, "
                   "0, 0, 1]}]}",
               4, "not a rigid transform");
  expect_error(read, head + kRow + "},\n    {" + kRow + "}]}", 4, "missing key \"scan\"");
  expect_error(read, head + kRow + "},\n    {\"scan\": \"b\"}]}", 4, "missing key \"matrix\"");
  expect_error(read,
               head + "\"matrix\": [1, 0, 0, 0,\n 0, 1, \"0\", 0,\n 0, 0, 1, 0, 0, 0, 0, 1]}]}", 4,
               "matrix value 7 is \"0\", expected a number");
  expect_error(read, "{\n  \"pose\": []\n}\n", 1, "missing key \"poses\"");
  expect_error(read, "{\n  \"poses\": {}\n}\n", 2, "\"poses\" must be an array");
  expect_error(read, "{\"poses\": [],\n \"frame\": \"world_to_scan\"}", 2,
               "expected \"scan_to_world\"");
  expect_error(read, "{\"poses\": [\n3,\n 4]}", 2, "expected an object");
}

TEST(PoseFiles, MalformedTextNamesTheLine) {
  auto read = [](const std::string& p) { return read_pose_text(p); };
  const std::string block = "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n";
  expect_error(read, "scan a\n1 0 0 0\n0 1 0 0\n0 0 1 O.5\n0 0 0 1\n", 4,
               "\"O.5\" is not a number");
  expect_error(read, "scan a\n1 0 0 0\n0 1 0 0\n0 0 1 0\nscan b\n" + block, 5,
               "the 4x4 of scan \"a\" has 3 rows before a new \"scan\" header");
  expect_error(read, block + "1 0 0 0\n0 1 0 0\n0 0 1 0\n", 7,
               "has 3 rows before the end of the file");
  expect_error(read, block + "scan b\n", 5, "scan \"b\" has 0 rows before the end");
  expect_error(read, "scan a\n1 0 0 0\n0 1 0 0\n0 0 -1 0\n0 0 0 1\n", 5,
               "(lines 2-5) is not a rigid transform: its rotation is a reflection");
  expect_error(read, "1 0 0 0 0\n", 1, "expected 4 numbers, found 5 values");
  expect_error(read, block + "scan   \n", 5, "has no name");
  expect_error(read, "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0.5 1\n", 4, "its last row is not 0 0 0 1");
}

TEST(PoseFiles, WritersRefuseWhatTheyCannotStoreAndLeaveTheFile) {
  test::TempDir dir;
  const std::string path = dir.file("p.txt");
  test::write_bytes(path, "keep me");
  auto poses = some_poses();
  poses[1].pose.linear() *= 1.1;
  EXPECT_THROW(write_pose_json(path, poses), InvalidArgument);
  EXPECT_THROW(write_pose_text(path, poses), InvalidArgument);
  poses = some_poses();
  poses[0].scan = "two\nlines";
  EXPECT_THROW(write_pose_text(path, poses), InvalidArgument);
  poses[0].scan = " padded";
  EXPECT_THROW(write_pose_text(path, poses), InvalidArgument);
  EXPECT_EQ(test::read_bytes(path), "keep me");
  write_pose_json(path, poses);  // JSON holds any name
  expect_same(read_pose_json(path), poses);
}

TEST(PoseFiles, AMissingFileIsAnIoError) {
  EXPECT_THROW(read_pose_json("/nonexistent/poses.json"), IoError);
  EXPECT_THROW(read_pose_text("/nonexistent/poses.txt"), IoError);
}

// Poses paired with names: by name (or file name) when all are found, else in order.
TEST(PosesFor, ByNameThenInOrderElseNothing) {
  Eigen::Isometry3d a = Eigen::Isometry3d::Identity(), b = a;
  b.translation() = Eigen::Vector3d(1, 2, 3);
  const std::vector<ScanPose> poses = {{"dir/a.png", a}, {"b.png", b}};
  auto got = poses_for(poses, std::vector<std::string>{"b.png", "other/a.png"});
  ASSERT_TRUE(got);
  EXPECT_TRUE((*got)[0].isApprox(b));
  EXPECT_TRUE((*got)[1].isApprox(a));
  got = poses_for(poses, std::vector<std::string>{"x", ""});  // unnamed: in order
  ASSERT_TRUE(got);
  EXPECT_TRUE((*got)[1].isApprox(b));
  EXPECT_FALSE(poses_for(poses, std::vector<std::string>{"x"}));     // neither pairs them
  EXPECT_TRUE(poses_for(poses, std::vector<std::string>{"b.png"}));  // a subset, by name
}

}  // namespace
}  // namespace cloudforge
