// PCD reading of every layout PCL writes, and exact round trips.
#include <cmath>
#include <cstring>
#include <filesystem>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/io/pcd/pcd.hpp"
#include "support/test_support.hpp"

using namespace cloudforge;

namespace {

PointCloud parse(const std::string& text, FileDescription* d = nullptr) {
  return parse_pcd(std::as_bytes(std::span(text.data(), text.size())), "mem.pcd", d);
}

std::string header(const std::string& fields, const std::string& size, const std::string& type,
                   const std::string& count, std::size_t n, const std::string& data) {
  return "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS " + fields + "\nSIZE " +
         size + "\nTYPE " + type + "\nCOUNT " + count + "\nWIDTH " + std::to_string(n) +
         "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(n) + "\nDATA " + data +
         "\n";
}

template <typename T>
void put(std::string& s, T v) {
  s.append(reinterpret_cast<const char*>(&v), sizeof(T));
}

}  // namespace

TEST(Pcd, RoundTripIsExactInEveryEncoding) {
  test::TempDir dir;
  PointCloud cloud = test::random_cloud(5000, 7);
  cloud.points[10] = Eigen::Vector3f::Constant(std::nanf(""));
  cloud.intensity[11] = std::numeric_limits<float>::infinity();
  for (Encoding e : {Encoding::Binary, Encoding::Compressed, Encoding::Ascii}) {
    const std::string path = dir.file("c.pcd");
    write_pcd(path, cloud, {.encoding = e});
    FileDescription d;
    const PointCloud back = read_pcd(path, &d);
    EXPECT_EQ(d.encoding, e);
    EXPECT_TRUE(back.identical_to(cloud)) << encoding_name(e);
  }
}

TEST(Pcd, OrganizedCloudKeepsLayoutNanPointsAndPose) {
  test::TempDir dir;
  PointCloud cloud = test::random_cloud(12, 3, false);
  cloud.width = 4;
  cloud.height = 3;
  cloud.points[5] = Eigen::Vector3f::Constant(std::nanf(""));
  cloud.sensor_pose.translation() = Eigen::Vector3f(1, 2, 3);
  cloud.sensor_pose.linear() =
      Eigen::AngleAxisf(static_cast<float>(M_PI), Eigen::Vector3f::UnitZ()).toRotationMatrix();
  const std::string path = dir.file("o.pcd");
  write_pcd(path, cloud, {.encoding = Encoding::Ascii});
  const PointCloud back = read_pcd(path);
  EXPECT_EQ(back.width, 4u);
  EXPECT_EQ(back.height, 3u);
  EXPECT_TRUE(std::isnan(back.points[5].x()));
  EXPECT_EQ(back.points[6], cloud.points[6]);
  EXPECT_TRUE(back.sensor_pose.isApprox(cloud.sensor_pose, 1e-6f));
}

TEST(Pcd, AlphaSurvivesAsRgba) {
  test::TempDir dir;
  PointCloud cloud = test::random_cloud(100, 9, false);
  cloud.colors.assign(100, Rgb8{10, 20, 30});
  Attribute& alpha = cloud.extra.add("alpha", ScalarType::UInt8, 1, 100);
  alpha.set(3, 0, 128);
  const std::string path = dir.file("a.pcd");
  write_pcd(path, cloud);
  FileDescription d;
  const PointCloud back = read_pcd(path, &d);
  EXPECT_EQ(d.fields[3].name, "rgba");
  EXPECT_EQ(d.fields[3].type, ScalarType::UInt32);
  ASSERT_NE(back.extra.find("alpha"), nullptr);
  EXPECT_EQ(back.extra.find("alpha")->get(3), 128.0);
  EXPECT_EQ(back.extra.find("alpha")->get(4), 0.0);
  EXPECT_EQ(back.colors[3], (Rgb8{10, 20, 30}));
}

TEST(Pcd, AsciiPackedRgbAsFloatOrInteger) {
  // 0x00ff8040 stored as the float with those bits (PCL < 1.7) and as its integer (PCL >= 1.7).
  std::uint32_t bits = 0x00ff8040u;
  float as_float;
  std::memcpy(&as_float, &bits, 4);
  char float_text[64];
  std::snprintf(float_text, sizeof(float_text), "%.9g", static_cast<double>(as_float));
  const std::string text = header("x y z rgb", "4 4 4 4", "F F F F", "1 1 1 1", 2, "ascii") +
                           "1 2 3 " + float_text + "\n4 5 6 16744512\n";
  const PointCloud c = parse(text);
  ASSERT_TRUE(c.has_colors());
  EXPECT_EQ(c.colors[0], (Rgb8{0xff, 0x80, 0x40}));
  EXPECT_EQ(c.colors[1], (Rgb8{0xff, 0x80, 0x40}));
  EXPECT_EQ(c.points[1], Eigen::Vector3f(4, 5, 6));
}

TEST(Pcd, PaddingCountAndTypedFieldsInBinary) {
  // x y z as doubles, `_` padding of 4 bytes, a uint16 intensity, a 3-count int8 descriptor.
  std::string text =
      header("x y z _ intensity desc", "8 8 8 1 2 1", "F F F U U I", "1 1 1 4 1 3", 2, "binary");
  for (int i = 0; i < 2; ++i) {
    put<double>(text, 0.5 + i);
    put<double>(text, -1.25);
    put<double>(text, 1e-3);
    put<std::uint32_t>(text, 0xdeadbeef);
    put<std::uint16_t>(text, static_cast<std::uint16_t>(1000 + i));
    for (int k = 0; k < 3; ++k) put<std::int8_t>(text, static_cast<std::int8_t>(-k - i));
  }
  FileDescription d;
  const PointCloud c = parse(text, &d);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c.points[1], Eigen::Vector3f(1.5f, -1.25f, 1e-3f));
  EXPECT_EQ(c.intensity[1], 1001.0f);
  const Attribute* desc = c.extra.find("desc");
  ASSERT_NE(desc, nullptr);
  EXPECT_EQ(desc->type, ScalarType::Int8);
  EXPECT_EQ(desc->count, 3u);
  EXPECT_EQ(desc->get(1, 2), -3.0);
  EXPECT_FALSE(c.extra.contains("_"));
  EXPECT_EQ(d.fields.size(), 6u);
}

TEST(Pcd, OldVersionHeaderWithoutViewpointOrCount) {
  const std::string text =
      "# .PCD v.5 - Point Cloud Data file format\nVERSION .5\nFIELDS x y z\nSIZE 4 4 4\n"
      "TYPE F F F\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n0.1 0.2 0.3\n\n-1 -2 -3\n";
  FileDescription d;
  const PointCloud c = parse(text, &d);
  EXPECT_EQ(d.version, ".5");
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c.points[0], Eigen::Vector3f(0.1f, 0.2f, 0.3f));
  EXPECT_EQ(c.points[1], Eigen::Vector3f(-1, -2, -3));
}

TEST(Pcd, PartialNormalsStayExtraFields) {
  const std::string text =
      header("x y z normal_x", "4 4 4 4", "F F F F", "1 1 1 1", 1, "ascii") + "1 2 3 0.5\n";
  const PointCloud c = parse(text);
  EXPECT_FALSE(c.has_normals());
  ASSERT_TRUE(c.extra.contains("normal_x"));
  EXPECT_EQ(c.extra.find("normal_x")->get(0), 0.5);
}

TEST(Pcd, CompressedWithManyFieldsRoundTrips) {
  test::TempDir dir;
  PointCloud cloud = test::random_cloud(70000, 11);
  cloud.width = 700;
  cloud.height = 100;
  write_pcd(dir.file("c.pcd"), cloud, {.encoding = Encoding::Compressed});
  EXPECT_TRUE(read_pcd(dir.file("c.pcd")).identical_to(cloud));
}

TEST(Pcd, EmptyCloudRoundTrips) {
  test::TempDir dir;
  PointCloud cloud;
  for (Encoding e : {Encoding::Binary, Encoding::Compressed, Encoding::Ascii}) {
    write_pcd(dir.file("e.pcd"), cloud, {.encoding = e});
    const PointCloud back = read_pcd(dir.file("e.pcd"));
    EXPECT_EQ(back.size(), 0u) << encoding_name(e);
  }
}

TEST(Pcd, WriteIsAtomicWhenCancelled) {
  test::TempDir dir;
  const std::string path = dir.file("keep.pcd");
  test::write_bytes(path, "precious");
  std::atomic<bool> cancel{false};
  Progress progress{[&](double, std::string_view) { cancel = true; }, &cancel};
  const PointCloud cloud = test::random_cloud(300000, 5, false);
  EXPECT_THROW(write_pcd(path, cloud, {.encoding = Encoding::Binary, .progress = progress}),
               Cancelled);
  EXPECT_EQ(test::read_bytes(path), "precious");
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(dir.path()))
    ++files;
  EXPECT_EQ(files, 1u) << "a temporary file was left behind";
}

TEST(Pcd, InvalidCloudIsRejectedBeforeTouchingTheTarget) {
  test::TempDir dir;
  const std::string path = dir.file("keep.pcd");
  test::write_bytes(path, "precious");
  PointCloud cloud = test::random_cloud(10, 5, false);
  cloud.normals.resize(3);
  EXPECT_THROW(write_pcd(path, cloud), InvalidArgument);
  EXPECT_EQ(test::read_bytes(path), "precious");
}

TEST(Pcd, SameBytesWhateverTheThreadCount) {
  test::TempDir dir;
  const PointCloud cloud = test::random_cloud(200000, 21);
  for (Encoding e : {Encoding::Ascii, Encoding::Compressed}) {
    set_thread_limit(1);
    write_pcd(dir.file("one.pcd"), cloud, {.encoding = e});
    set_thread_limit(0);
    write_pcd(dir.file("all.pcd"), cloud, {.encoding = e});
    EXPECT_EQ(test::read_bytes(dir.file("one.pcd")), test::read_bytes(dir.file("all.pcd")));
  }
}

TEST(Pcd, PlainXyzFastPathMatchesTheGeneralReader) {
  test::TempDir dir;
  PointCloud cloud = test::random_cloud(30000, 17, false);
  cloud.points[5] = Eigen::Vector3f::Constant(std::nanf(""));
  cloud.width = 300;
  cloud.height = 100;
  cloud.sensor_pose.translation() = Eigen::Vector3f(0.5f, 0, 2);
  const std::string path = dir.file("xyz.pcd");
  write_pcd(path, cloud);
  FileDescription fast_description, general_description;
  const PointCloud fast = read_pcd(path, &fast_description);  // straight into the points array
  const std::string bytes = test::read_bytes(path);
  const PointCloud general =
      parse_pcd(std::as_bytes(std::span(bytes.data(), bytes.size())), path, &general_description);
  EXPECT_TRUE(fast.identical_to(general));
  EXPECT_TRUE(fast.identical_to(cloud));
  EXPECT_EQ(fast_description.fields.size(), general_description.fields.size());
  EXPECT_EQ(fast_description.encoding, Encoding::Binary);

  // A truncated file fails on the fast path with the general path's message.
  test::write_bytes(path, bytes.substr(0, bytes.size() - 100));
  try {
    read_pcd(path);
    FAIL() << "no error";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("POINTS says 30000 (12 bytes each)"), std::string::npos)
        << e.what();
  }
}
