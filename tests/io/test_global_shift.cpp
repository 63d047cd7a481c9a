// The global shift of large coordinates (docs/FORMATS.md): survey clouds read in double keep
// millimetres through every format, small clouds are untouched, large labels stay exact.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cloudforge/io/io.hpp"
#include "cloudforge/io/obj/obj.hpp"
#include "cloudforge/io/pcd/pcd.hpp"
#include "cloudforge/io/ply/ply.hpp"
#include "cloudforge/io/text/xyz.hpp"
#include "support/test_support.hpp"

using namespace cloudforge;
using cloudforge::test::TempDir;

namespace {

// UTM-like true coordinates: x ~ 500000.123, y ~ 4100000.456, z ~ 12.3, at millimetre steps
// within a few metres (float32 alone is 3 cm / 50 cm apart there).
std::vector<Eigen::Vector3d> utm_points() {
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i < 200; ++i) {
    p.push_back({500000.123 + 0.001 * i, 4100000.456 + 0.017 * (i % 13), 12.345 + 0.003 * (i % 7)});
  }
  return p;
}

std::string xyz_text(const std::vector<Eigen::Vector3d>& points) {
  std::string text = "# x y z\n";
  char line[128];
  for (const auto& p : points) {
    std::snprintf(line, sizeof(line), "%.3f %.3f %.3f\n", p.x(), p.y(), p.z());
    text += line;
  }
  return text;
}

// A cloud holding `points` exactly as a reader of double coordinates does.
PointCloud shifted_cloud(const std::vector<Eigen::Vector3d>& points) {
  PointCloud c;
  c.origin = {500000.0, 4100000.0, 0.0};
  for (const auto& p : points) c.points.push_back((p - c.origin).cast<float>());
  c.set_unorganized();
  return c;
}

double max_error(const PointCloud& c, const std::vector<Eigen::Vector3d>& truth) {
  EXPECT_EQ(c.size(), truth.size());
  double worst = 0.0;
  for (std::size_t i = 0; i < std::min(c.size(), truth.size()); ++i) {
    const Eigen::Vector3d p = c.origin + c.points[i].cast<double>();
    worst = std::max(worst, (p - truth[i]).lpNorm<Eigen::Infinity>());
  }
  return worst;
}

// The PCD x y z fields written by write_pcd, from its header.
std::string pcd_header(const std::string& path) {
  const std::string bytes = test::read_bytes(path);
  return bytes.substr(0, bytes.find("DATA"));
}

}  // namespace

TEST(GlobalShift, XyzTextIsReadInDoubleAndShifted) {
  TempDir dir;
  const auto truth = utm_points();
  test::write_bytes(dir.file("utm.xyz"), xyz_text(truth));
  const PointCloud c = read_xyz(dir.file("utm.xyz"));
  EXPECT_EQ(c.origin, Eigen::Vector3d(500000.0, 4100000.0, 0.0));
  EXPECT_LT(max_error(c, truth), 1e-6);
  // float32 of the true coordinates is what the reader gave before: centimetres off.
  double float_error = 0.0;
  for (const auto& p : truth) {
    for (int k = 0; k < 3; ++k) {
      const float narrowed = static_cast<float>(p[k]);
      float_error = std::max(float_error, std::fabs(static_cast<double>(narrowed) - p[k]));
    }
  }
  EXPECT_GT(float_error, 0.01);
}

TEST(GlobalShift, EveryFormatRoundTripsTrueCoordinates) {
  TempDir dir;
  const auto truth = utm_points();
  test::write_bytes(dir.file("utm.xyz"), xyz_text(truth));
  const PointCloud read = read_point_cloud(dir.file("utm.xyz"));
  for (const char* file : {"a.pcd", "b.ply", "c.xyz", "d.csv"}) {
    const std::string name = file;
    for (const Encoding e : {Encoding::Ascii, Encoding::Binary}) {
      const bool text = name.ends_with("xyz") || name.ends_with("csv");
      if (text && e != Encoding::Ascii) continue;
      SCOPED_TRACE(name + " " + std::string(encoding_name(e)));
      write_point_cloud(dir.file(name), read, {.encoding = e});
      const PointCloud back = read_point_cloud(dir.file(name));
      EXPECT_EQ(back.origin, read.origin);
      EXPECT_LT(max_error(back, truth), 1e-6);
      // Written again, the file is the same: the shift is stable.
      write_point_cloud(dir.file("again_" + name), back, {.encoding = e});
      EXPECT_EQ(test::read_bytes(dir.file("again_" + name)), test::read_bytes(dir.file(name)));
    }
  }
  write_pcd(dir.file("f8.pcd"), read, {.encoding = Encoding::Compressed});
  EXPECT_NE(pcd_header(dir.file("f8.pcd")).find("SIZE 8 8 8"), std::string::npos);
  EXPECT_LT(max_error(read_pcd(dir.file("f8.pcd")), truth), 1e-6);
  // No sensor pose stays none; a real one is written in true coordinates and read back.
  EXPECT_NE(pcd_header(dir.file("f8.pcd")).find("VIEWPOINT 0 0 0 1 0 0 0"), std::string::npos);
  PointCloud posed = read;
  posed.sensor_pose.translation() = Eigen::Vector3f(1, 2, 3);
  write_pcd(dir.file("posed.pcd"), posed);
  EXPECT_NE(pcd_header(dir.file("posed.pcd")).find("VIEWPOINT 500001 4100002 3 1 0 0 0"),
            std::string::npos);
  EXPECT_EQ(read_pcd(dir.file("posed.pcd")).sensor_pose.translation(), Eigen::Vector3f(1, 2, 3));
  // Text formats print the true coordinates with the millimetres they were given.
  write_point_cloud(dir.file("mm.xyz"), read);
  EXPECT_NE(test::read_bytes(dir.file("mm.xyz")).find("\n500000.123 4100000.456 12.345\n"),
            std::string::npos);
}

TEST(GlobalShift, ObjWritesTrueCoordinates) {
  TempDir dir;
  const auto truth = utm_points();
  write_point_cloud(dir.file("p.obj"), shifted_cloud(truth));
  const std::string text = test::read_bytes(dir.file("p.obj"));
  EXPECT_NE(text.find("\nv 500000.123 4100000.456 12.345\n"), std::string::npos);
}

TEST(GlobalShift, DoublePlyAndPcdFromOtherToolsAreShifted) {
  TempDir dir;
  const auto truth = utm_points();
  // An ascii PLY of double x y z, as CloudCompare writes survey clouds.
  std::string ply = "ply\nformat ascii 1.0\nelement vertex " + std::to_string(truth.size()) +
                    "\nproperty double x\nproperty double y\nproperty double z\nend_header\n";
  std::string pcd = "VERSION 0.7\nFIELDS x y z\nSIZE 8 8 8\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " +
                    std::to_string(truth.size()) + "\nHEIGHT 1\nPOINTS " +
                    std::to_string(truth.size()) + "\nDATA ascii\n";
  std::string bin_pcd = pcd.substr(0, pcd.find("DATA")) + "DATA binary\n";
  std::string bin_ply = "ply\nformat binary_little_endian 1.0\nelement vertex " +
                        std::to_string(truth.size()) +
                        "\nproperty double x\nproperty double y\nproperty double z\nend_header\n";
  char line[128];
  for (const auto& p : truth) {
    std::snprintf(line, sizeof(line), "%.3f %.3f %.3f\n", p.x(), p.y(), p.z());
    ply += line;
    pcd += line;
    const double xyz[3] = {p.x(), p.y(), p.z()};
    bin_pcd.append(reinterpret_cast<const char*>(xyz), sizeof(xyz));
    bin_ply.append(reinterpret_cast<const char*>(xyz), sizeof(xyz));
  }
  test::write_bytes(dir.file("a.ply"), ply);
  test::write_bytes(dir.file("a.pcd"), pcd);
  test::write_bytes(dir.file("b.pcd"), bin_pcd);
  test::write_bytes(dir.file("b.ply"), bin_ply);
  for (const char* file : {"a.ply", "a.pcd", "b.pcd", "b.ply"}) {
    const std::string name = file;
    SCOPED_TRACE(name);
    const PointCloud c = read_point_cloud(dir.file(name));
    EXPECT_EQ(c.origin, Eigen::Vector3d(500000.0, 4100000.0, 0.0));
    EXPECT_LT(max_error(c, truth), 1e-6);
  }
}

TEST(GlobalShift, SmallCoordinatesKeepTheirFilesAndNoOrigin) {
  TempDir dir;
  // Below the threshold (1e5 m) nothing changes, even in double: today's float32 points.
  const std::string text = "# x y z\n99999.5 -3.25 0.1\n1.5 2.5 3.5\n";
  test::write_bytes(dir.file("s.xyz"), text);
  const PointCloud c = read_xyz(dir.file("s.xyz"));
  EXPECT_FALSE(c.has_origin());
  EXPECT_EQ(c.points[0], Eigen::Vector3f(99999.5f, -3.25f, 0.1f));
  write_pcd(dir.file("s.pcd"), c);
  EXPECT_NE(pcd_header(dir.file("s.pcd")).find("SIZE 4 4 4"), std::string::npos);
  write_xyz(dir.file("t.xyz"), c);
  EXPECT_EQ(test::read_bytes(dir.file("t.xyz")), "# x y z\n99999.5 -3.25 0.1\n1.5 2.5 3.5\n");
}

TEST(GlobalShift, OriginIsTheFirstFinitePointOnTheKilometreGrid) {
  TempDir dir;
  test::write_bytes(dir.file("n.xyz"), "nan nan nan\n-731499.6 12.0 250600\n-731000 0 250000\n");
  const PointCloud c = read_xyz(dir.file("n.xyz"));
  EXPECT_EQ(c.origin, Eigen::Vector3d(-731000.0, 0.0, 251000.0));
  EXPECT_TRUE(c.points[0].hasNaN());
  EXPECT_NEAR(c.points[1].x(), -499.6, 1e-4);
  EXPECT_NEAR(c.points[1].z(), -400.0, 1e-4);
}

TEST(GlobalShift, CoordinatesParsedAsDoubleGiveTheSameFloatsAsBefore) {
  // Where the double lies exactly halfway between two floats, narrowing it would round again:
  // 1 + 2^-24 is such a value, and its decimal form just above rounds up as a float.
  const std::string text = "1.00000005960464477539062500001 0 0\n0.1 0.2 0.3\n";
  const auto* data = reinterpret_cast<const std::byte*>(text.data());
  const PointCloud c = parse_xyz(std::span<const std::byte>(data, text.size()), "mem.xyz");
  EXPECT_EQ(c.points[0].x(), std::nextafter(1.0f, 2.0f));
  EXPECT_EQ(c.points[1], Eigen::Vector3f(0.1f, 0.2f, 0.3f));
}

TEST(GlobalShift, LabelsAbove2To24AndInt64ColumnsStayExact) {
  TempDir dir;
  // XYZ text: an integer column with values above 2^24 becomes int64 (float would skip them).
  test::write_bytes(dir.file("l.xyz"),
                    "# x y z label weight\n0 0 0 16777217 0.5\n1 1 1 9007199254740991 1\n");
  const PointCloud c = read_xyz(dir.file("l.xyz"));
  const Attribute* label = c.extra.find("label");
  ASSERT_NE(label, nullptr);
  ASSERT_EQ(label->type, ScalarType::Int64);
  EXPECT_EQ(label->as<std::int64_t>()[0], 16777217);
  EXPECT_EQ(label->as<std::int64_t>()[1], 9007199254740991);
  EXPECT_EQ(c.extra.find("weight")->type, ScalarType::Float32);  // small values: as before
  write_xyz(dir.file("l2.xyz"), c);
  EXPECT_NE(test::read_bytes(dir.file("l2.xyz")).find(" 9007199254740991 "), std::string::npos);

  // PCD and PLY keep uint32 and int64 fields raw, in every encoding.
  PointCloud raw;
  raw.points = {{0, 0, 0}, {1, 2, 3}};
  raw.set_unorganized();
  Attribute& u = raw.extra.add("label", ScalarType::UInt32, 1, 2);
  u.as<std::uint32_t>()[0] = 16777217u;
  u.as<std::uint32_t>()[1] = 4294967295u;
  Attribute& big = raw.extra.add("gps_id", ScalarType::Int64, 1, 2);
  big.as<std::int64_t>()[0] = 9007199254740993;  // not a double
  big.as<std::int64_t>()[1] = -5;
  for (const Encoding e : {Encoding::Ascii, Encoding::Binary, Encoding::Compressed}) {
    write_pcd(dir.file("r.pcd"), raw, {.encoding = e});
    const PointCloud back = read_pcd(dir.file("r.pcd"));
    EXPECT_EQ(back.extra.find("label")->as<std::uint32_t>()[0], 16777217u);
    EXPECT_EQ(back.extra.find("label")->as<std::uint32_t>()[1], 4294967295u);
    EXPECT_EQ(back.extra.find("gps_id")->as<std::int64_t>()[0], 9007199254740993);
  }
  for (const Encoding e : {Encoding::Ascii, Encoding::Binary}) {
    write_ply(dir.file("r.ply"), raw, {.encoding = e});
    const PointCloud back = read_ply_cloud(dir.file("r.ply"));
    EXPECT_EQ(back.extra.find("label")->as<std::uint32_t>()[0], 16777217u);
    const Attribute* id = back.extra.find("gps_id");
    ASSERT_NE(id, nullptr);
    EXPECT_EQ(load_as_double(id->type, id->bytes.data() + id->value_size()), -5.0);
    std::int64_t first = 0;  // written as int64 (a note): no other PLY type holds it
    ASSERT_EQ(id->type, ScalarType::Int64);
    std::memcpy(&first, id->bytes.data(), 8);
    EXPECT_EQ(first, 9007199254740993);
  }
}
