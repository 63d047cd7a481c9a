#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <random>
#include <span>
#include <string>

#include "cloudforge/core/error.hpp"
#include "cloudforge/io/ply/ply.hpp"
#include "support/test_support.hpp"

namespace cloudforge {
namespace {

std::span<const std::byte> as_bytes(const std::string& s) {
  return {reinterpret_cast<const std::byte*>(s.data()), s.size()};
}

TriangleMesh parse_mesh(const std::string& text, FileDescription* d = nullptr) {
  return parse_ply_mesh(as_bytes(text), "mem.ply", d);
}

PointCloud parse_cloud(const std::string& text, FileDescription* d = nullptr) {
  return parse_ply_cloud(as_bytes(text), "mem.ply", d);
}

// Appends `value` in little- or big-endian byte order.
template <typename T>
void put(std::string& out, T value, bool big_endian = false) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  if (big_endian) std::reverse(bytes, bytes + sizeof(T));
  out.append(bytes, sizeof(T));
}

// The IoError message `parse` throws for `bytes` (fails the test when none is thrown).
std::string io_error(const std::string& bytes) {
  try {
    parse_mesh(bytes);
  } catch (const IoError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no IoError for input of " << bytes.size() << " bytes";
  return {};
}

constexpr const char* kAsciiCloudHeader =
    "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
    "property float z\nend_header\n";

std::string binary_xyz_header(const std::string& format, std::size_t vertices) {
  return "ply\nformat " + format + " 1.0\nelement vertex " + std::to_string(vertices) +
         "\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
}

// random_cloud(n, seed, false) plus every optional array. test::random_cloud(n, seed, true) keeps
// references into the AttributeMap across add() calls (dangling once the map grows), so the
// attributes are added here one lookup at a time.
PointCloud attributed_cloud(std::size_t n, std::uint32_t seed) {
  PointCloud cloud = test::random_cloud(n, seed, false);
  std::mt19937 rng(seed + 1);
  std::uniform_real_distribution<float> coord(-10.0f, 10.0f);
  std::uniform_int_distribution<int> byte(0, 255);
  cloud.extra.add("curvature", ScalarType::Float32, 1, n);
  cloud.extra.add("label", ScalarType::UInt16, 1, n);
  cloud.extra.add("hist", ScalarType::Float64, 3, n);
  Attribute& curvature = *cloud.extra.find("curvature");
  Attribute& label = *cloud.extra.find("label");
  Attribute& hist = *cloud.extra.find("hist");
  for (std::size_t i = 0; i < n; ++i) {
    cloud.normals.push_back(Eigen::Vector3f(coord(rng), coord(rng), coord(rng)).normalized());
    cloud.colors.push_back({static_cast<std::uint8_t>(byte(rng)),
                            static_cast<std::uint8_t>(byte(rng)),
                            static_cast<std::uint8_t>(byte(rng))});
    cloud.intensity.push_back(coord(rng) * 100.0f);
    curvature.set(i, 0, coord(rng) * 0.01);
    label.set(i, 0, byte(rng) * 200);
    for (std::size_t c = 0; c < 3; ++c) hist.set(i, c, static_cast<double>(coord(rng)) / 3.0);
  }
  return cloud;
}

PointCloud round_trip(const PointCloud& cloud, Encoding encoding) {
  test::TempDir dir;
  const std::string path = dir.file("cloud.ply");
  write_ply(path, cloud, {.encoding = encoding});
  return read_ply_cloud(path);
}

TriangleMesh round_trip(const TriangleMesh& mesh, Encoding encoding) {
  test::TempDir dir;
  const std::string path = dir.file("mesh.ply");
  write_ply(path, mesh, {.encoding = encoding});
  return read_ply_mesh(path);
}

TriangleMesh textured_mesh() {
  TriangleMesh mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.5f, 0.5f, 1.0f / 3.0f}};
  mesh.triangles = {{0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {3, 0, 4}};
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    mesh.vertex_normals.push_back(mesh.vertices[i].normalized());
    mesh.vertex_colors.push_back({static_cast<std::uint8_t>(40 * i), 7, 255});
  }
  for (std::size_t c = 0; c < 3 * mesh.triangles.size(); ++c) {
    mesh.triangle_uvs.emplace_back(0.1f * static_cast<float>(c), 1.0f / static_cast<float>(c + 3));
  }
  Attribute& quality = mesh.vertex_extra.add("quality", ScalarType::Float64, 1, 5);
  for (std::size_t i = 0; i < 5; ++i) quality.set(i, 0, 0.1 * static_cast<double>(i));
  return mesh;
}

// ---------------------------------------------------------------------------------------------
// Round trips.

class PlyRoundTrip : public ::testing::TestWithParam<Encoding> {};

TEST_P(PlyRoundTrip, RandomCloudIsIdentical) {
  const PointCloud cloud = attributed_cloud(2500, 7);
  const PointCloud back = round_trip(cloud, GetParam());
  EXPECT_TRUE(back.identical_to(cloud));
  EXPECT_EQ(back.extra.find("hist")->count, 3u);
}

TEST_P(PlyRoundTrip, PlainCloudAndNaNsAreIdentical) {
  PointCloud cloud = test::random_cloud(100, 3, false);
  cloud.points[5].x() = std::numeric_limits<float>::quiet_NaN();
  cloud.points[6].y() = std::numeric_limits<float>::infinity();
  const PointCloud back = round_trip(cloud, GetParam());
  EXPECT_TRUE(back.identical_to(cloud));
  EXPECT_FALSE(back.has_normals());
}

TEST_P(PlyRoundTrip, ColourAlphaIsKept) {
  PointCloud cloud = test::random_cloud(50, 11, false);
  cloud.colors.assign(50, Rgb8{1, 2, 3});
  Attribute& alpha = cloud.extra.add("alpha", ScalarType::UInt8, 1, 50);
  for (std::size_t i = 0; i < 50; ++i) alpha.set(i, 0, static_cast<double>(i * 5));
  const PointCloud back = round_trip(cloud, GetParam());
  EXPECT_TRUE(back.identical_to(cloud));
}

TEST_P(PlyRoundTrip, EmptyCloudIsIdentical) {
  PointCloud cloud;
  cloud.set_unorganized();
  EXPECT_TRUE(round_trip(cloud, GetParam()).identical_to(cloud));
}

TEST_P(PlyRoundTrip, MeshWithUvsNormalsColoursIsIdentical) {
  const TriangleMesh mesh = textured_mesh();
  const TriangleMesh back = round_trip(mesh, GetParam());
  EXPECT_TRUE(back.identical_to(mesh));
  EXPECT_EQ(back.triangle_uvs.size(), 12u);
}

TEST_P(PlyRoundTrip, MeshReadAsCloudGivesVertices) {
  const TriangleMesh mesh = textured_mesh();
  test::TempDir dir;
  write_ply(dir.file("m.ply"), mesh, {.encoding = GetParam()});
  FileDescription d;
  const PointCloud cloud = read_ply_cloud(dir.file("m.ply"), &d);
  EXPECT_TRUE(cloud.identical_to(mesh.to_point_cloud()));
  EXPECT_EQ(d.faces, 4u);
  EXPECT_EQ(d.points, 5u);
}

std::string encoding_label(const ::testing::TestParamInfo<Encoding>& info) {
  switch (info.param) {
    case Encoding::Binary:
      return "BinaryLittleEndian";
    case Encoding::BinaryBigEndian:
      return "BinaryBigEndian";
    default:
      return "Ascii";
  }
}

INSTANTIATE_TEST_SUITE_P(Ply, PlyRoundTrip,
                         ::testing::Values(Encoding::Binary, Encoding::BinaryBigEndian,
                                           Encoding::Ascii),
                         encoding_label);

TEST(PlyWrite, HeaderNamesTypesAndAlphaOnce) {
  PointCloud cloud = attributed_cloud(3, 1);
  cloud.extra.add("alpha", ScalarType::UInt8, 1, 3);
  test::TempDir dir;
  write_ply(dir.file("c.ply"), cloud, {.encoding = Encoding::Ascii, .comment = "hello\nworld"});
  const std::string text = test::read_bytes(dir.file("c.ply"));
  EXPECT_NE(text.find("format ascii 1.0\ncomment hello\ncomment world\nelement vertex 3\n"),
            std::string::npos);
  EXPECT_NE(text.find("property float x\nproperty float y\nproperty float z\n"
                      "property float nx\nproperty float ny\nproperty float nz\n"
                      "property uchar red\nproperty uchar green\nproperty uchar blue\n"
                      "property uchar alpha\nproperty float intensity\n"
                      "property float curvature\nproperty ushort label\n"
                      "property double hist_0\nproperty double hist_1\nproperty double hist_2\n"
                      "end_header\n"),
            std::string::npos)
      << text;
}

TEST(PlyWrite, CompressedEncodingIsRejected) {
  test::TempDir dir;
  EXPECT_THROW(
      write_ply(dir.file("c.ply"), attributed_cloud(3, 1), {.encoding = Encoding::Compressed}),
      InvalidArgument);
  EXPECT_FALSE(std::filesystem::exists(dir.file("c.ply")));
}

TEST(PlyWrite, FailedWriteKeepsTheOldFile) {
  test::TempDir dir;
  const std::string path = dir.file("keep.ply");
  write_ply(path, textured_mesh());
  const std::string before = test::read_bytes(path);
  TriangleMesh bad = textured_mesh();
  bad.triangles[2][1] = 99;  // out of range
  EXPECT_THROW(write_ply(path, bad), InvalidArgument);
  EXPECT_EQ(test::read_bytes(path), before);
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()),
                          std::filesystem::directory_iterator()),
            1);  // no temporary left behind
}

TEST(PlyWrite, UnwritableExtrasAreRejected) {
  TriangleMesh mesh = textured_mesh();
  mesh.vertex_extra.add("short", ScalarType::Float32, 1, 2);
  test::TempDir dir;
  EXPECT_THROW(write_ply(dir.file("m.ply"), mesh), InvalidArgument);
  TriangleMesh with_alpha = textured_mesh();
  with_alpha.vertex_extra.add("alpha", ScalarType::UInt8, 1, 1);  // goes beside the colours
  EXPECT_THROW(write_ply(dir.file("m.ply"), with_alpha), InvalidArgument);
  EXPECT_FALSE(std::filesystem::exists(dir.file("m.ply")));
  PointCloud clash = attributed_cloud(4, 2);
  clash.extra.add("intensity", ScalarType::Float32, 1, 4);  // the cloud has intensity already
  EXPECT_THROW(write_ply(dir.file("c.ply"), clash), InvalidArgument);
  PointCloud spaced = attributed_cloud(4, 2);
  spaced.extra.add("two words", ScalarType::Float32, 1, 4);
  EXPECT_THROW(write_ply(dir.file("c.ply"), spaced), InvalidArgument);
}

// ---------------------------------------------------------------------------------------------
// Reading hand-made files.

TEST(PlyRead, AsciiQuadAndPentagonAreFanTriangulated) {
  const std::string text =
      "ply\r\nformat ascii 1.0\r\ncomment made by hand\r\nelement vertex 6\r\n"
      "property float x\r\nproperty float y\r\nproperty float z\r\n"
      "element face 2\r\nproperty list uchar int vertex_indices\r\nend_header\r\n"
      "0 0 0\r\n1 0 0\r\n1 1 0\r\n0 1 0\r\n2 2 0\r\n3 3 0\r\n"
      "4 0 1 2 3\r\n5 1 2 4 5 3\r\n";
  FileDescription d;
  const TriangleMesh mesh = parse_mesh(text, &d);
  const std::vector<Triangle> expected = {{0, 1, 2}, {0, 2, 3}, {1, 2, 4}, {1, 4, 5}, {1, 5, 3}};
  EXPECT_EQ(mesh.triangles, expected);
  EXPECT_EQ(mesh.vertices[5], Eigen::Vector3f(3, 3, 0));
  EXPECT_EQ(d.faces, 2u);
  EXPECT_EQ(d.points, 6u);
  EXPECT_EQ(d.encoding, Encoding::Ascii);
  EXPECT_EQ(d.version, "1.0");
  ASSERT_EQ(d.comments.size(), 1u);
  EXPECT_EQ(d.comments[0], "made by hand");
}

TEST(PlyRead, TexcoordsAreFannedWithTheCorners) {
  const std::string text =
      "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar uint vertex_index\n"
      "property list uchar float texcoord\nend_header\n"
      "0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3 8 0 0 1 0 1 1 0 1\n";
  const TriangleMesh mesh = parse_mesh(text);
  ASSERT_EQ(mesh.triangles.size(), 2u);
  ASSERT_EQ(mesh.triangle_uvs.size(), 6u);
  EXPECT_EQ(mesh.triangle_uvs[3], Eigen::Vector2f(0, 0));  // second triangle is (0, 2, 3)
  EXPECT_EQ(mesh.triangle_uvs[4], Eigen::Vector2f(1, 1));
  EXPECT_EQ(mesh.triangle_uvs[5], Eigen::Vector2f(0, 1));
}

TEST(PlyRead, ExtraElementIsSkippedInAscii) {
  const std::string text =
      "ply\nformat ascii 1.0\nobj_info scanner 3\nelement vertex 3\nproperty float x\n"
      "property float y\nproperty float z\nelement edge 2\nproperty int vertex1\n"
      "property int vertex2\nproperty list uchar float weights\nelement face 1\n"
      "property list uchar int vertex_indices\nend_header\n"
      "0 0 0\n1 0 0\n0 1 0\n0 1 2 0.5 0.25\n1 2 0\n3 2 1 0\n";
  FileDescription d;
  const TriangleMesh mesh = parse_mesh(text, &d);
  ASSERT_EQ(mesh.triangles.size(), 1u);
  EXPECT_EQ(mesh.triangles[0], (Triangle{2, 1, 0}));
  ASSERT_EQ(d.comments.size(), 1u);
  EXPECT_EQ(d.comments[0], "scanner 3");
}

TEST(PlyRead, ExtraElementIsSkippedInBinary) {
  std::string bytes =
      "ply\nformat binary_little_endian 1.0\nelement material 1\nproperty uchar ambient\n"
      "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "element edge 2\nproperty int vertex1\nproperty list ushort short path\n"
      "element face 1\nproperty uchar flags\nproperty list uchar int vertex_indices\n"
      "end_header\n";
  put<std::uint8_t>(bytes, 9);
  for (float v : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f}) put(bytes, v);
  put<std::int32_t>(bytes, 0);
  put<std::uint16_t>(bytes, 2);
  put<std::int16_t>(bytes, 1);
  put<std::int16_t>(bytes, 2);
  put<std::int32_t>(bytes, 1);
  put<std::uint16_t>(bytes, 0);
  put<std::uint8_t>(bytes, 77);
  put<std::uint8_t>(bytes, 3);
  for (std::int32_t i : {0, 2, 1}) put(bytes, i);
  const TriangleMesh mesh = parse_mesh(bytes);
  ASSERT_EQ(mesh.vertices.size(), 3u);
  EXPECT_EQ(mesh.vertices[1], Eigen::Vector3f(1, 0, 0));
  ASSERT_EQ(mesh.triangles.size(), 1u);
  EXPECT_EQ(mesh.triangles[0], (Triangle{0, 2, 1}));
}

TEST(PlyRead, BigEndianBytesDecodeToKnownValues) {
  std::string bytes =
      "ply\nformat binary_big_endian 1.0\nelement vertex 2\nproperty double x\n"
      "property float y\nproperty short z\nproperty uint label\nproperty list uchar int junk\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  const double xs[2] = {1.5, -2.25};
  for (int i = 0; i < 2; ++i) {
    put(bytes, xs[i], true);
    put(bytes, 0.125f * static_cast<float>(i + 1), true);
    put<std::int16_t>(bytes, static_cast<std::int16_t>(-300 * (i + 1)), true);
    put<std::uint32_t>(bytes, 0x01020304u + static_cast<std::uint32_t>(i), true);
    put<std::uint8_t>(bytes, 1);
    put<std::int32_t>(bytes, 5, true);
  }
  put<std::uint8_t>(bytes, 3);
  for (std::int32_t i : {1, 0, 1}) put(bytes, i, true);
  FileDescription d;
  const TriangleMesh mesh = parse_mesh(bytes, &d);
  EXPECT_EQ(d.encoding, Encoding::BinaryBigEndian);
  ASSERT_EQ(mesh.vertices.size(), 2u);
  EXPECT_EQ(mesh.vertices[0], Eigen::Vector3f(1.5f, 0.125f, -300.0f));
  EXPECT_EQ(mesh.vertices[1], Eigen::Vector3f(-2.25f, 0.25f, -600.0f));
  const Attribute* label = mesh.vertex_extra.find("label");
  ASSERT_NE(label, nullptr);
  EXPECT_EQ(label->type, ScalarType::UInt32);
  EXPECT_EQ(label->get(1), static_cast<double>(0x01020305u));
  EXPECT_EQ(mesh.triangles[0], (Triangle{1, 0, 1}));
  ASSERT_EQ(d.fields.size(), 5u);
  EXPECT_TRUE(d.fields[4].is_list);
  EXPECT_EQ(d.fields[0].type, ScalarType::Float64);
}

TEST(PlyRead, IntegerAndDoubleCoordinates) {
  const std::string text =
      "ply\nformat ascii 1.0\nelement vertex 2\nproperty uchar x\nproperty short y\n"
      "property double z\nend_header\n255 -32768 0.1\n0 7 -1e300\n";
  const PointCloud cloud = parse_cloud(text);
  ASSERT_EQ(cloud.size(), 2u);
  EXPECT_EQ(cloud.points[0], Eigen::Vector3f(255.0f, -32768.0f, 0.1f));
  EXPECT_EQ(cloud.points[1].head<2>(), Eigen::Vector2f(0.0f, 7.0f));
  EXPECT_EQ(cloud.points[1].z(), -std::numeric_limits<float>::infinity());
  EXPECT_EQ(cloud.width, 2u);
  EXPECT_EQ(cloud.height, 1u);
}

TEST(PlyRead, BinaryIntegerCoordinates) {
  std::string bytes =
      "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty char x\n"
      "property ushort y\nproperty int z\nend_header\n";
  put<std::int8_t>(bytes, -5);
  put<std::uint16_t>(bytes, 60000);
  put<std::int32_t>(bytes, -123456);
  const PointCloud cloud = parse_cloud(bytes);
  ASSERT_EQ(cloud.size(), 1u);
  EXPECT_EQ(cloud.points[0], Eigen::Vector3f(-5.0f, 60000.0f, -123456.0f));
}

TEST(PlyRead, FloatColoursAreScaledAndIntegerColoursMapped) {
  const std::string text =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nproperty float diffuse_red\nproperty double diffuse_green\n"
      "property ushort diffuse_blue\nproperty float alpha\nend_header\n"
      "0 0 0 0 1 65535 1\n0 0 0 0.5 0.25 0 0.5\n0 0 0 -1 2 257 0\n";
  const PointCloud cloud = parse_cloud(text);
  ASSERT_EQ(cloud.colors.size(), 3u);
  EXPECT_EQ(cloud.colors[0], (Rgb8{0, 255, 255}));
  EXPECT_EQ(cloud.colors[1], (Rgb8{128, 64, 0}));
  EXPECT_EQ(cloud.colors[2], (Rgb8{0, 255, 1}));
  const Attribute* alpha = cloud.extra.find("alpha");
  ASSERT_NE(alpha, nullptr);
  EXPECT_EQ(alpha->type, ScalarType::UInt8);
  EXPECT_EQ(alpha->get(0), 255.0);
  EXPECT_EQ(alpha->get(1), 128.0);
}

TEST(PlyRead, NamedFieldsMapToArraysAndExtras) {
  const std::string text =
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
      "property float z\nproperty float normal_x\nproperty float normal_y\n"
      "property float normal_z\nproperty uchar r\nproperty uchar g\nproperty uchar b\n"
      "property ushort scalar_intensity\nproperty int flags\nproperty float nx\n"
      "property list uchar float feature\nend_header\n"
      "1 2 3 0 0 1 10 20 30 500 -7 0.5 2 9 9\n";
  const PointCloud cloud = parse_cloud(text);
  ASSERT_EQ(cloud.size(), 1u);
  EXPECT_EQ(cloud.normals[0], Eigen::Vector3f(0, 0, 1));
  EXPECT_EQ(cloud.colors[0], (Rgb8{10, 20, 30}));
  EXPECT_EQ(cloud.intensity[0], 500.0f);
  ASSERT_EQ(cloud.extra.size(), 2u);
  EXPECT_EQ(cloud.extra.find("flags")->type, ScalarType::Int32);
  EXPECT_EQ(cloud.extra.find("flags")->get(0), -7.0);
  EXPECT_EQ(cloud.extra.find("nx")->get(0), 0.5);  // a lone nx is just an extra
  // A mesh has no intensity array: the field stays an extra with its own type.
  const TriangleMesh mesh = parse_mesh(text);
  EXPECT_EQ(mesh.vertex_extra.find("scalar_intensity")->type, ScalarType::UInt16);
}

TEST(PlyRead, RealCubeFile) {
  CLOUDFORGE_REQUIRE_DATA(path, "meshes/cube.ply");
  FileDescription d;
  const TriangleMesh mesh = read_ply_mesh(path, &d);
  EXPECT_EQ(d.format, FileFormat::Ply);
  EXPECT_EQ(d.encoding, Encoding::Binary);
  EXPECT_EQ(d.points, 24u);
  EXPECT_EQ(d.faces, 12u);
  ASSERT_EQ(mesh.vertices.size(), 24u);
  ASSERT_EQ(mesh.triangles.size(), 12u);
  for (const Eigen::Vector3f& v : mesh.vertices) {
    for (int k = 0; k < 3; ++k) EXPECT_EQ(std::fabs(v[k]), 1.0f);
  }
  EXPECT_NO_THROW(mesh.validate());
  const PointCloud cloud = read_ply_cloud(path);
  EXPECT_EQ(cloud.size(), 24u);
}

TEST(PlyRead, ParallelDecodeMatchesForLargeClouds) {
  // Larger than one parallel chunk, so several threads decode different row ranges.
  const PointCloud cloud = attributed_cloud(100000, 5);
  EXPECT_TRUE(round_trip(cloud, Encoding::Binary).identical_to(cloud));
  EXPECT_TRUE(round_trip(cloud, Encoding::BinaryBigEndian).identical_to(cloud));
}

// ---------------------------------------------------------------------------------------------
// Bad input: IoError naming the file and the line or byte.

TEST(PlyErrors, EmptyFile) {
  EXPECT_NE(io_error("").find("mem.ply:1:"), std::string::npos);
}

TEST(PlyErrors, MissingMagic) {
  EXPECT_NE(io_error("plx\nformat ascii 1.0\nend_header\n").find("mem.ply:1:"), std::string::npos);
}

TEST(PlyErrors, UnknownFormat) {
  const std::string m = io_error("ply\nformat binary_middle_endian 1.0\nend_header\n");
  EXPECT_NE(m.find("mem.ply:2:"), std::string::npos) << m;
  EXPECT_NE(m.find("binary_middle_endian"), std::string::npos) << m;
}

TEST(PlyErrors, UnknownType) {
  const std::string m =
      io_error("ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\nend_header\n");
  EXPECT_NE(m.find("mem.ply:4:"), std::string::npos) << m;
  EXPECT_NE(m.find("quad"), std::string::npos) << m;
}

TEST(PlyErrors, PropertyBeforeElement) {
  const std::string m = io_error("ply\nformat ascii 1.0\nproperty float x\nend_header\n");
  EXPECT_NE(m.find("mem.ply:3:"), std::string::npos) << m;
}

TEST(PlyErrors, MissingEndHeader) {
  const std::string m = io_error("ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\n");
  EXPECT_NE(m.find("mem.ply:4:"), std::string::npos) << m;
  EXPECT_NE(m.find("end_header"), std::string::npos) << m;
}

TEST(PlyErrors, VertexWithoutCoordinates) {
  const std::string m =
      io_error("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n");
  EXPECT_NE(m.find("mem.ply:3:"), std::string::npos) << m;
}

TEST(PlyErrors, TruncatedBinaryVertices) {
  std::string bytes = binary_xyz_header("binary_little_endian", 3);
  const std::size_t header = bytes.size();
  for (int i = 0; i < 8; ++i) put(bytes, 1.0f);
  const std::string m = io_error(bytes);
  EXPECT_NE(m.find("mem.ply: byte " + std::to_string(header)), std::string::npos) << m;
  EXPECT_NE(m.find("expected 36 bytes for vertex data, file has 32"), std::string::npos) << m;
}

TEST(PlyErrors, TruncatedBinaryFaces) {
  std::string bytes =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
      "property float y\nproperty float z\nelement face 2\n"
      "property list uchar int vertex_indices\nend_header\n";
  for (int i = 0; i < 9; ++i) put(bytes, 0.0f);
  put<std::uint8_t>(bytes, 3);
  for (std::int32_t i : {0, 1, 2}) put(bytes, i);
  put<std::uint8_t>(bytes, 3);
  put<std::int32_t>(bytes, 0);
  const std::string m = io_error(bytes);
  EXPECT_NE(m.find("mem.ply: byte"), std::string::npos) << m;
}

TEST(PlyErrors, NonNumericAsciiValue) {
  const std::string m = io_error(std::string(kAsciiCloudHeader) + "1 2 3\n4 five 6\n");
  EXPECT_NE(m.find("mem.ply:9:"), std::string::npos) << m;
  EXPECT_NE(m.find("five"), std::string::npos) << m;
}

TEST(PlyErrors, WrongNumberOfAsciiValues) {
  EXPECT_NE(io_error(std::string(kAsciiCloudHeader) + "1 2 3 4\n4 5 6\n").find("mem.ply:8:"),
            std::string::npos);
  EXPECT_NE(io_error(std::string(kAsciiCloudHeader) + "1 2 3\n4 5\n").find("mem.ply:9:"),
            std::string::npos);
}

TEST(PlyErrors, MissingAsciiRows) {
  const std::string m = io_error(std::string(kAsciiCloudHeader) + "1 2 3\n");
  EXPECT_NE(m.find("mem.ply:9:"), std::string::npos) << m;
}

TEST(PlyErrors, FirstBadAsciiRowIsReportedWhateverTheThreads) {
  std::string text =
      "ply\nformat ascii 1.0\nelement vertex 20000\nproperty float x\n"
      "property float y\nproperty float z\nend_header\n";
  for (int i = 0; i < 20000; ++i) text += (i == 15000 || i == 19000) ? "1 x 2\n" : "1 2 3\n";
  const std::string m = io_error(text);
  EXPECT_NE(m.find("mem.ply:" + std::to_string(7 + 15000 + 1) + ":"), std::string::npos) << m;
}

TEST(PlyErrors, HugeDeclaredVertexCountThrowsBeforeAllocating) {
  std::string bytes = binary_xyz_header("binary_little_endian", 4000000000u);
  put(bytes, 1.0f);
  const std::string m = io_error(bytes);
  EXPECT_NE(m.find("expected 48000000000 bytes for vertex data"), std::string::npos) << m;
  std::string text =
      "ply\nformat ascii 1.0\nelement vertex 4000000000\nproperty float x\n"
      "property float y\nproperty float z\nend_header\n1 2 3\n";
  EXPECT_NE(io_error(text).find("mem.ply:9:"), std::string::npos);
  // A count whose byte size overflows 64 bits.
  std::string huge = binary_xyz_header("binary_little_endian", 0);
  huge.replace(huge.find("vertex 0"), 8, "vertex 18446744073709551615");
  EXPECT_NE(io_error(huge).find("byte"), std::string::npos);
}

TEST(PlyErrors, HugeDeclaredFaceCountThrowsBeforeAllocating) {
  std::string bytes =
      "ply\nformat binary_little_endian 1.0\nelement vertex 0\nproperty float x\n"
      "property float y\nproperty float z\nelement face 3000000000\n"
      "property list uchar int vertex_indices\nend_header\n";
  put<std::uint8_t>(bytes, 3);
  EXPECT_NE(io_error(bytes).find("for face data"), std::string::npos);
}

TEST(PlyErrors, NegativeAndAbsurdListCounts) {
  std::string negative =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
      "property float y\nproperty float z\nelement face 1\n"
      "property list int int vertex_indices\nend_header\n";
  for (int i = 0; i < 9; ++i) put(negative, 0.0f);
  std::string absurd = negative;
  put<std::int32_t>(negative, -3);
  for (std::int32_t i : {0, 1, 2}) put(negative, i);
  EXPECT_NE(io_error(negative).find("negative count"), std::string::npos);
  put<std::int32_t>(absurd, 2000000000);
  for (std::int32_t i : {0, 1, 2}) put(absurd, i);
  const std::string m = io_error(absurd);
  EXPECT_NE(m.find("byte"), std::string::npos) << m;
  EXPECT_NE(m.find("2000000000"), std::string::npos) << m;
  const std::string ascii =
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
      "property float z\nproperty list int float junk\nend_header\n1 2 3 -1\n";
  EXPECT_NE(io_error(ascii).find("mem.ply:9:"), std::string::npos);
}

TEST(PlyErrors, FaceIndexOutOfRange) {
  const std::string text =
      "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
      "property float z\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0\n1 1 1\n3 0 1 0\n3 0 1 2\n";
  const std::string m = io_error(text);
  EXPECT_NE(m.find("mem.ply:13:"), std::string::npos) << m;
  EXPECT_NE(m.find("face 1 uses vertex 2"), std::string::npos) << m;

  std::string bytes =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
      "property float y\nproperty float z\nelement face 1\n"
      "property list uchar int vertex_indices\nend_header\n";
  for (int i = 0; i < 9; ++i) put(bytes, 0.0f);
  put<std::uint8_t>(bytes, 3);
  for (std::int32_t i : {0, -1, 2}) put(bytes, i);
  const std::string b = io_error(bytes);
  EXPECT_NE(b.find("byte"), std::string::npos) << b;
  EXPECT_NE(b.find("face 0 uses vertex -1"), std::string::npos) << b;
}

TEST(PlyErrors, FaceWithTooFewCorners) {
  std::string text =
      "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0\n1 1 1\n2 0 1\n";
  const std::string m = io_error(text);
  EXPECT_NE(m.find("mem.ply:12:"), std::string::npos) << m;
  EXPECT_NE(m.find("face 0 has 2 vertices"), std::string::npos) << m;
}

TEST(PlyErrors, MissingFileNamesThePath) {
  try {
    read_ply_mesh("/nonexistent/dir/x.ply");
    FAIL() << "no IoError";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/x.ply"), std::string::npos);
  }
}

// Every truncation and many random byte changes of valid files either parse or throw IoError.
TEST(PlyErrors, MangledFilesNeverCrash) {
  test::TempDir dir;
  std::vector<std::string> files;
  for (Encoding e : {Encoding::Binary, Encoding::BinaryBigEndian, Encoding::Ascii}) {
    write_ply(dir.file("m.ply"), textured_mesh(), {.encoding = e});
    files.push_back(test::read_bytes(dir.file("m.ply")));
  }
  std::mt19937 rng(42);
  std::size_t errors = 0;
  for (const std::string& file : files) {
    for (std::size_t cut = 0; cut < file.size(); ++cut) {
      try {
        parse_mesh(file.substr(0, cut));
      } catch (const IoError&) {
        ++errors;
      }
    }
    for (int trial = 0; trial < 3000; ++trial) {
      std::string mangled = file;
      for (int k = 0; k < 3; ++k) {
        mangled[rng() % mangled.size()] = static_cast<char>(rng() % 256);
      }
      try {
        parse_mesh(mangled);
        parse_cloud(mangled);
      } catch (const IoError&) {
        ++errors;
      }
    }
  }
  EXPECT_GT(errors, files[0].size());  // most truncations fail
}

TEST(PlyRead, PlainXyzFastPathMatchesTheGeneralReader) {
  test::TempDir dir;
  PointCloud cloud = test::random_cloud(20000, 23, false);
  cloud.points[3] = Eigen::Vector3f::Constant(std::nanf(""));
  const std::string path = dir.file("xyz.ply");
  write_ply(path, cloud);
  FileDescription fast_d, general_d;
  const PointCloud fast = read_ply_cloud(path, &fast_d);  // straight into the points array
  const std::string bytes = test::read_bytes(path);
  const PointCloud general =
      parse_ply_cloud(std::as_bytes(std::span(bytes.data(), bytes.size())), path, &general_d);
  EXPECT_TRUE(fast.identical_to(general));
  EXPECT_TRUE(fast.identical_to(cloud));
  EXPECT_EQ(fast_d.points, general_d.points);
  EXPECT_EQ(fast_d.fields.size(), general_d.fields.size());
  EXPECT_EQ(fast_d.comments, general_d.comments);
  // Truncated: the general path's error.
  test::write_bytes(path, bytes.substr(0, bytes.size() - 7));
  EXPECT_THROW(read_ply_cloud(path), IoError);
}

}  // namespace
// Issue 11 #23: tristrips are read (strips, -1 restarts, alternating winding), not dropped.
TEST(PlyRead, TristripsAreTriangulated) {
  const std::string header =
      "ply\nformat ascii 1.0\nelement vertex 6\nproperty float x\nproperty float y\n"
      "property float z\nelement tristrips 1\nproperty list int int vertex_indices\nend_header\n"
      "0 0 0\n1 0 0\n0 1 0\n1 1 0\n0 2 0\n1 2 0\n";
  // 0 1 2 3 (two triangles), restart, 2 3 4 5 with a degenerate joint 5 5 skipped.
  const TriangleMesh mesh = parse_mesh(header + "10 0 1 2 3 -1 2 3 4 5 5\n");
  const std::vector<Triangle> expected = {{0, 1, 2}, {2, 1, 3}, {2, 3, 4}, {4, 3, 5}};
  EXPECT_EQ(mesh.triangles, expected);
  // Binary gives the same.
  std::string binary =
      "ply\nformat binary_little_endian 1.0\nelement vertex 6\nproperty float x\n"
      "property float y\nproperty float z\nelement tristrips 1\n"
      "property list int int vertex_indices\nend_header\n";
  const float xy[6][2] = {{0, 0}, {1, 0}, {0, 1}, {1, 1}, {0, 2}, {1, 2}};
  for (const auto& v : xy) put(binary, v[0]), put(binary, v[1]), put(binary, 0.0f);
  put<std::int32_t>(binary, 10);
  for (std::int32_t i : {0, 1, 2, 3, -1, 2, 3, 4, 5, 5}) put(binary, i);
  EXPECT_EQ(parse_mesh(binary).triangles, expected);
  EXPECT_NE(io_error(header + "3 0 1 9\n").find("vertex 9"), std::string::npos);
}

// Issue 11: 64-bit integer fields become a type classic PLY readers accept, or a note.
TEST(PlyWrite, Int64FieldsAreNarrowedWhenExactOrNoted) {
  test::TempDir dir;
  PointCloud cloud;
  cloud.points = {{0, 0, 0}, {1, 1, 1}};
  cloud.set_unorganized();
  Attribute& small = cloud.extra.add("small", ScalarType::Int64, 1, 2);
  small.set(0, 0, -5.0), small.set(1, 0, 70000.0);
  Attribute& big = cloud.extra.add("big", ScalarType::UInt64, 1, 2);
  big.set(1, 0, 1e12);
  Attribute& huge = cloud.extra.add("huge", ScalarType::Int64, 1, 2);
  const std::int64_t huge_value = (std::int64_t{1} << 62) + 1;
  std::memcpy(huge.bytes.data(), &huge_value, 8);
  std::vector<std::string> notes;
  write_ply(
      dir.file("c.ply"), cloud,
      {.encoding = Encoding::Ascii, .notes = [&](const std::string& n) { notes.push_back(n); }});
  const std::string text = test::read_bytes(dir.file("c.ply"));
  EXPECT_NE(text.find("property int small"), std::string::npos) << text;
  EXPECT_NE(text.find("property double big"), std::string::npos) << text;
  EXPECT_NE(text.find("property int64 huge"), std::string::npos) << text;
  EXPECT_EQ(notes.size(), 3u);
  const PointCloud back = read_ply_cloud(dir.file("c.ply"));
  EXPECT_EQ(back.extra.find("small")->get(1), 70000.0);
  EXPECT_EQ(back.extra.find("big")->get(1), 1e12);
}

}  // namespace cloudforge
