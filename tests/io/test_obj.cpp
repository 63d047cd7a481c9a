// OBJ codec: parsing rules, exact round trips, bad input and the real meshes in $CLOUDFORGE_DATA.
#include <atomic>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/io/obj/obj.hpp"
#include "support/test_support.hpp"

using namespace cloudforge;
using cloudforge::test::TempDir;

namespace {

TriangleMesh parse_text(const std::string& text, FileDescription* description = nullptr) {
  const auto* data = reinterpret_cast<const std::byte*>(text.data());
  return parse_obj(std::span<const std::byte>(data, text.size()), "mem.obj", description);
}

// The IoError message of parsing `text`, or "" when it parses.
std::string parse_error(const std::string& text) {
  try {
    parse_text(text);
  } catch (const IoError& e) {
    return e.what();
  }
  return "";
}

bool is_nan3(const Eigen::Vector3f& v) {
  return v.array().isNaN().all();
}

TriangleMesh random_mesh(std::size_t vertices, std::size_t triangles, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> coord(-5.0f, 5.0f);
  std::uniform_int_distribution<std::uint32_t> index(0, static_cast<std::uint32_t>(vertices - 1));
  std::uniform_int_distribution<int> byte(0, 255);
  TriangleMesh mesh;
  for (std::size_t i = 0; i < vertices; ++i) {
    mesh.vertices.emplace_back(coord(rng), coord(rng), coord(rng));
    mesh.vertex_normals.push_back(Eigen::Vector3f(coord(rng), coord(rng), coord(rng)).normalized());
    mesh.vertex_colors.push_back({static_cast<std::uint8_t>(byte(rng)),
                                  static_cast<std::uint8_t>(byte(rng)),
                                  static_cast<std::uint8_t>(byte(rng))});
  }
  // Every vertex is used by a face so that its normal is referenced and survives.
  for (std::size_t t = 0; t < triangles; ++t) {
    const auto first = static_cast<std::uint32_t>((3 * t) % vertices);
    mesh.triangles.push_back({first, index(rng), index(rng)});
    for (int c = 0; c < 3; ++c) mesh.triangle_uvs.emplace_back(coord(rng) / 5.0f, coord(rng));
  }
  return mesh;
}

}  // namespace

TEST(ObjRead, ParsesEveryFaceCornerForm) {
  const TriangleMesh mesh = parse_text(
      "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
      "vt 0.25 0.5\nvt 0.75\n"
      "vn 0 0 1\n"
      "f 1 2 3\n"
      "f 1/1 2/2 3/1\n"
      "f 1//1 3//1 4//1\n"
      "f 2/2/1 3/1/1 4/2/1\n");
  ASSERT_EQ(mesh.vertices.size(), 4u);
  ASSERT_EQ(mesh.triangles.size(), 4u);
  EXPECT_EQ(mesh.triangles[2], (Triangle{0, 2, 3}));
  EXPECT_EQ(mesh.triangles[3], (Triangle{1, 2, 3}));
  ASSERT_EQ(mesh.triangle_uvs.size(), 12u);
  EXPECT_TRUE(mesh.triangle_uvs[0].array().isNaN().all());  // "f 1 2 3" has no vt
  EXPECT_EQ(mesh.triangle_uvs[3], Eigen::Vector2f(0.25f, 0.5f));
  EXPECT_EQ(mesh.triangle_uvs[4], Eigen::Vector2f(0.75f, 0.0f));  // missing v defaults to 0
  EXPECT_TRUE(mesh.triangle_uvs[6].array().isNaN().all());        // "1//1" has no vt
  EXPECT_EQ(mesh.triangle_uvs[9], Eigen::Vector2f(0.75f, 0.0f));
  ASSERT_EQ(mesh.vertex_normals.size(), 4u);
  for (const auto& n : mesh.vertex_normals) EXPECT_EQ(n, Eigen::Vector3f(0, 0, 1));
  EXPECT_NO_THROW(mesh.validate());
}

TEST(ObjRead, FanTriangulatesPolygonsKeepingWinding) {
  const TriangleMesh mesh =
      parse_text("v 0 0 0\nv 1 0 0\nv 2 1 0\nv 1 2 0\nv 0 1 0\nf 1 2 3 4 5\nf 5 4 3 2\n");
  ASSERT_EQ(mesh.triangles.size(), 5u);
  EXPECT_EQ(mesh.triangles[0], (Triangle{0, 1, 2}));
  EXPECT_EQ(mesh.triangles[1], (Triangle{0, 2, 3}));
  EXPECT_EQ(mesh.triangles[2], (Triangle{0, 3, 4}));
  EXPECT_EQ(mesh.triangles[3], (Triangle{4, 3, 2}));
  EXPECT_EQ(mesh.triangles[4], (Triangle{4, 2, 1}));
  EXPECT_TRUE(mesh.triangle_uvs.empty());
  EXPECT_TRUE(mesh.vertex_normals.empty());
}

TEST(ObjRead, NegativeIndicesCountBackFromTheElementsSoFar) {
  const TriangleMesh mesh = parse_text(
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0.5 0.5\nvn 1 0 0\nf -3/-1/-1 -2/-1/-1 -1/-1/-1\n"
      "v 5 5 5\nv 6 5 5\nv 5 6 5\nvn 0 1 0\nf -3//-1 -2//-1 -1//-1\nf 1 -1 2\n");
  ASSERT_EQ(mesh.triangles.size(), 3u);
  EXPECT_EQ(mesh.triangles[0], (Triangle{0, 1, 2}));
  EXPECT_EQ(mesh.triangles[1], (Triangle{3, 4, 5}));
  EXPECT_EQ(mesh.triangles[2], (Triangle{0, 5, 1}));
  EXPECT_EQ(mesh.vertex_normals[0], Eigen::Vector3f(1, 0, 0));
  EXPECT_EQ(mesh.vertex_normals[4], Eigen::Vector3f(0, 1, 0));
}

TEST(ObjRead, LastReferencedNormalWinsAndUnreferencedVerticesAreNaN) {
  const TriangleMesh mesh = parse_text(
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 9 9 9\nvn 1 0 0\nvn 0 1 0\n"
      "f 1//1 2//1 3//1\nf 1//2 3//2 2\n");
  ASSERT_EQ(mesh.vertex_normals.size(), 4u);
  EXPECT_EQ(mesh.vertex_normals[0], Eigen::Vector3f(0, 1, 0));
  EXPECT_EQ(mesh.vertex_normals[1], Eigen::Vector3f(1, 0, 0));  // second face gives 2 no vn
  EXPECT_EQ(mesh.vertex_normals[2], Eigen::Vector3f(0, 1, 0));
  EXPECT_TRUE(is_nan3(mesh.vertex_normals[3]));
}

TEST(ObjRead, UnreferencedNormalsPairWithVerticesOnlyWhenCountsMatch) {
  const TriangleMesh points = parse_text("v 0 0 0\nv 1 0 0\nvn 0 0 1\nvn 0 1 0\n");
  ASSERT_EQ(points.vertex_normals.size(), 2u);
  EXPECT_EQ(points.vertex_normals[1], Eigen::Vector3f(0, 1, 0));
  EXPECT_TRUE(parse_text("v 0 0 0\nv 1 0 0\nvn 0 0 1\n").vertex_normals.empty());
}

TEST(ObjRead, ColorsOnlyWhenEveryVertexHasThem) {
  const TriangleMesh colored = parse_text("v 0 0 0 1 0 0.5\nv 1 0 0 0 1 0.2\n");
  ASSERT_EQ(colored.vertex_colors.size(), 2u);
  EXPECT_EQ(colored.vertex_colors[0], (Rgb8{255, 0, 128}));
  EXPECT_EQ(colored.vertex_colors[1], (Rgb8{0, 255, 51}));
  const TriangleMesh partial = parse_text("v 0 0 0 1 0 0.5\nv 1 0 0\nv 2 0 0 1 1 1\n");
  EXPECT_EQ(partial.vertices.size(), 3u);
  EXPECT_TRUE(partial.vertex_colors.empty());
  // Values above 1 mean the file stores 0..255 colours.
  const TriangleMesh bytes = parse_text("v 0 0 0 255 0 17\nv 1 0 0 1 2 3\n");
  ASSERT_EQ(bytes.vertex_colors.size(), 2u);
  EXPECT_EQ(bytes.vertex_colors[0], (Rgb8{255, 0, 17}));
  EXPECT_EQ(bytes.vertex_colors[1], (Rgb8{1, 2, 3}));
}

TEST(ObjRead, IgnoresCommentsGroupsMaterialsAndJoinsContinuations) {
  FileDescription description;
  const TriangleMesh mesh = parse_text(
      "# made by hand\r\n#\r\nmtllib a.mtl\r\no thing\r\ng part\r\ns 1\r\nusemtl red\r\n"
      "v 0 0 0 # trailing comment\r\n\r\n   \r\nv 1 0 0\r\nv \\\r\n 0 1 0\r\nvp 0.5\r\n"
      "f 1 2 \\\r\n3\r\nl 1 2\r\np 1\r\ncstype bezier\r\n",
      &description);
  ASSERT_EQ(mesh.vertices.size(), 3u);
  EXPECT_EQ(mesh.vertices[2], Eigen::Vector3f(0, 1, 0));
  ASSERT_EQ(mesh.triangles.size(), 1u);
  EXPECT_EQ(mesh.triangles[0], (Triangle{0, 1, 2}));
  ASSERT_EQ(description.comments.size(), 1u);
  EXPECT_EQ(description.comments[0], "made by hand");
}

TEST(ObjRead, DescriptionCountsFaceLinesAndNamesFields) {
  FileDescription description;
  parse_text(
      "v 0 0 0 1 1 1\nv 1 0 0 1 1 1\nv 0 1 0 1 1 1\nv 1 1 0 1 1 1\nvn 0 0 1\n"
      "f 1//1 2//1 3//1 4//1\n",
      &description);
  EXPECT_EQ(description.format, FileFormat::Obj);
  EXPECT_EQ(description.encoding, Encoding::Ascii);
  EXPECT_EQ(description.points, 4u);
  EXPECT_EQ(description.faces, 1u);
  std::string names;
  for (const auto& f : description.fields) names += f.name + " ";
  EXPECT_EQ(names, "x y z nx ny nz r g b ");
}

TEST(ObjRoundTrip, FullMeshIsIdentical) {
  TempDir dir;
  const TriangleMesh mesh = random_mesh(500, 900, 7);
  const std::string path = dir.file("mesh.obj");
  write_obj(path, mesh);
  EXPECT_TRUE(test::read_bytes(path).starts_with("# cloudforge"));
  const TriangleMesh back = read_obj(path);
  EXPECT_TRUE(back.identical_to(mesh));
}

TEST(ObjRoundTrip, EveryColorByteSurvives) {
  TempDir dir;
  TriangleMesh mesh;
  for (int c = 0; c < 256; ++c) {
    mesh.vertices.emplace_back(static_cast<float>(c), 0.0f, 0.0f);
    const auto b = static_cast<std::uint8_t>(c);
    mesh.vertex_colors.push_back({b, static_cast<std::uint8_t>(255 - c), b});
  }
  write_obj(dir.file("colors.obj"), mesh);
  EXPECT_TRUE(read_obj(dir.file("colors.obj")).identical_to(mesh));
}

TEST(ObjRoundTrip, PointsWithNormalsAndNonFiniteValues) {
  TempDir dir;
  TriangleMesh mesh;
  const float inf = std::numeric_limits<float>::infinity();
  mesh.vertices = {{1e-30f, -0.1f, 3e38f}, {-inf, inf, 0.0f}};
  mesh.vertex_normals = {{0, 0, 1}, {0.6f, 0.8f, 0}};
  write_obj(dir.file("points.obj"), mesh);
  EXPECT_TRUE(read_obj(dir.file("points.obj")).identical_to(mesh));
}

TEST(ObjRoundTrip, MissingUvsStayNaN) {
  TempDir dir;
  TriangleMesh mesh = parse_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0.5 0.5\nf 1/1 2 3/1\n");
  ASSERT_EQ(mesh.triangle_uvs.size(), 3u);
  write_obj(dir.file("uv.obj"), mesh);
  EXPECT_TRUE(read_obj(dir.file("uv.obj")).identical_to(mesh));
}

TEST(ObjRoundTrip, EmptyMesh) {
  TempDir dir;
  write_obj(dir.file("empty.obj"), TriangleMesh{});
  EXPECT_TRUE(read_obj(dir.file("empty.obj")).identical_to(TriangleMesh{}));
}

TEST(ObjWrite, InvalidMeshThrowsAndKeepsTheExistingFile) {
  TempDir dir;
  const std::string path = dir.file("keep.obj");
  test::write_bytes(path, "v 0 0 0\n");
  TriangleMesh bad;
  bad.vertices = {{0, 0, 0}};
  bad.triangles = {{0, 0, 1}};
  EXPECT_THROW(write_obj(path, bad), InvalidArgument);
  EXPECT_EQ(test::read_bytes(path), "v 0 0 0\n");
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()), {}), 1);
}

TEST(ObjWrite, CancellationThrowsAndLeavesNoFile) {
  TempDir dir;
  std::atomic<bool> cancel{true};
  Progress progress;
  progress.cancel = &cancel;
  EXPECT_THROW(write_obj(dir.file("c.obj"), random_mesh(40000, 40000, 3), {.progress = progress}),
               Cancelled);
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

TEST(ObjBadInput, MissingFile) {
  TempDir dir;
  try {
    read_obj(dir.file("absent.obj"));
    FAIL() << "expected IoError";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("no such file"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("absent.obj"), std::string::npos) << e.what();
  }
}

TEST(ObjBadInput, EmptyFileIsAnEmptyMesh) {
  TempDir dir;
  test::write_bytes(dir.file("empty.obj"), "");
  FileDescription description;
  const TriangleMesh mesh = read_obj(dir.file("empty.obj"), &description);
  EXPECT_TRUE(mesh.empty());
  EXPECT_TRUE(mesh.triangles.empty());
  EXPECT_EQ(description.points, 0u);
}

TEST(ObjBadInput, NonNumericCoordinateNamesFileLineAndToken) {
  TempDir dir;
  const std::string path = dir.file("bad.obj");
  test::write_bytes(path, "# header\nv 0 0 0\nv 1 zero 0\n");
  try {
    read_obj(path);
    FAIL() << "expected IoError";
  } catch (const IoError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("bad.obj:3:"), std::string::npos) << what;
    EXPECT_NE(what.find("'zero'"), std::string::npos) << what;
    EXPECT_EQ(e.position_kind(), PositionKind::Line);
    EXPECT_EQ(e.position(), 3u);
  }
}

TEST(ObjBadInput, FaceIndexOutOfRange) {
  EXPECT_NE(parse_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n").find("mem.obj:4: vertex index 4"),
            std::string::npos);
  // Indices refer to the elements defined above the face.
  EXPECT_NE(parse_error("v 0 0 0\nv 1 0 0\nf 1 2 3\nv 0 1 0\n").find("mem.obj:3:"),
            std::string::npos);
  EXPECT_NE(parse_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/2 2/1 3/1\n")
                .find(":5: texture coordinate index 2"),
            std::string::npos);
  EXPECT_NE(parse_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1//1 2//1 3//1\n").find(":4: normal index"),
            std::string::npos);
}

TEST(ObjBadInput, FaceIndexZero) {
  EXPECT_NE(parse_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n").find(":4: vertex index 0"),
            std::string::npos);
}

TEST(ObjBadInput, NegativeIndexBeyondTheStart) {
  EXPECT_NE(parse_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -4\n").find(":4: relative vertex"),
            std::string::npos);
}

TEST(ObjBadInput, FaceWithTwoCorners) {
  EXPECT_NE(parse_error("v 0 0 0\nv 1 0 0\n\nf 1 2\n").find("mem.obj:4: a face needs at least 3"),
            std::string::npos);
}

TEST(ObjBadInput, MalformedLinesNameTheirLine) {
  EXPECT_NE(parse_error("v 0 0\n").find(":1: a vertex needs"), std::string::npos);
  EXPECT_NE(parse_error("v 0 0 0\nvn 0 1\n").find(":2: a normal needs"), std::string::npos);
  EXPECT_NE(parse_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n").find(":4: 'x' is not a face"),
            std::string::npos);
  EXPECT_NE(parse_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3/1/1/1\n").find(":4: face corner"),
            std::string::npos);
  // A continued line reports the line it starts on.
  EXPECT_NE(parse_error("v 0 0 0\nv 1 \\\n0 bad\n").find(":2: 'bad'"), std::string::npos);
}

TEST(ObjBadInput, CancelledRead) {
  std::string text;
  for (int i = 0; i < 200000; ++i) text += "v 1 2 3\n";
  std::atomic<bool> cancel{true};
  Progress progress;
  progress.cancel = &cancel;
  const auto* data = reinterpret_cast<const std::byte*>(text.data());
  EXPECT_THROW(parse_obj(std::span<const std::byte>(data, text.size()), "big.obj", nullptr,
                         {.progress = progress}),
               Cancelled);
}

// --- Real meshes -------------------------------------------------------------------------------

namespace {

struct ObjCounts {
  std::size_t vertices = 0, triangles = 0, faces = 0, normals = 0, uvs = 0;
  std::vector<std::string> vt_lines;            // "u v" text of each vt line
  std::vector<std::string> first_face_corners;  // tokens of the first f line
};

// A deliberately naive count, independent of the parser: "v " lines, and corners per "f " line.
ObjCounts count_by_scanning(const std::string& path) {
  std::ifstream in(path);
  ObjCounts counts;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream words(line);
    std::string keyword, word;
    words >> keyword;
    if (keyword == "v") ++counts.vertices;
    if (keyword == "vn") ++counts.normals;
    if (keyword == "vt") {
      ++counts.uvs;
      counts.vt_lines.push_back(line.substr(3));
    }
    if (keyword != "f") continue;
    std::size_t corners = 0;
    while (words >> word) {
      ++corners;
      if (counts.faces == 0) counts.first_face_corners.push_back(word);
    }
    ++counts.faces;
    counts.triangles += corners - 2;
  }
  return counts;
}

// The first triangle's uvs against the vt lines its corners name (positive indices assumed).
void expect_first_triangle_uvs(const TriangleMesh& mesh, const ObjCounts& counts) {
  ASSERT_GE(counts.first_face_corners.size(), 3u);
  for (std::size_t c = 0; c < 3; ++c) {
    const std::string& corner = counts.first_face_corners[c];
    const std::size_t slash = corner.find('/');
    EXPECT_EQ(std::stoul(corner.substr(0, slash)) - 1, mesh.triangles[0][c]);
    if (counts.uvs == 0) continue;
    const std::string& vt = counts.vt_lines.at(std::stoul(corner.substr(slash + 1)) - 1);
    char* rest = nullptr;
    const float u = std::strtof(vt.c_str(), &rest);
    const float v = std::strtof(rest, nullptr);
    EXPECT_EQ(mesh.triangle_uvs[c], Eigen::Vector2f(u, v)) << corner;
  }
}

}  // namespace

class ObjRealData : public ::testing::TestWithParam<const char*> {};

TEST_P(ObjRealData, CountsIndicesBoundsAndRoundTrip) {
  CLOUDFORGE_REQUIRE_DATA(path, std::string("meshes/") + GetParam());
  const ObjCounts expected = count_by_scanning(path);
  FileDescription description;
  const TriangleMesh mesh = read_obj(path, &description);
  EXPECT_EQ(mesh.vertices.size(), expected.vertices);
  EXPECT_EQ(mesh.triangles.size(), expected.triangles);
  EXPECT_EQ(description.points, expected.vertices);
  EXPECT_EQ(description.faces, expected.faces);
  EXPECT_EQ(mesh.vertex_normals.empty(), expected.normals == 0);
  EXPECT_EQ(mesh.triangle_uvs.size(), expected.uvs == 0 ? 0 : 3 * expected.triangles);
  for (const Triangle& t : mesh.triangles) {
    for (std::uint32_t v : t) ASSERT_LT(v, mesh.vertices.size());
  }
  expect_first_triangle_uvs(mesh, expected);
  Eigen::AlignedBox3f box;
  for (const auto& p : mesh.vertices) box.extend(p);
  EXPECT_TRUE(box.min().allFinite() && box.max().allFinite());
  EXPECT_GT(box.volume(), 0.0f);
  EXPECT_NO_THROW(mesh.validate());

  TempDir dir;
  write_obj(dir.file("copy.obj"), mesh);
  EXPECT_TRUE(read_obj(dir.file("copy.obj")).identical_to(mesh));
}

namespace {

// "stanford-bunny.obj" -> "stanford_bunny" (test names allow only letters, digits and '_').
std::string mesh_test_name(const ::testing::TestParamInfo<const char*>& param) {
  std::string name = param.param;
  name = name.substr(0, name.find('.'));
  for (char& c : name) {
    if (c == '-') c = '_';
  }
  return name;
}

}  // namespace

INSTANTIATE_TEST_SUITE_P(ObjMeshes, ObjRealData,
                         ::testing::Values("stanford-bunny.obj", "fandisk.obj", "spot.obj",
                                           "teapot.obj", "suzanne.obj", "cow.obj"),
                         mesh_test_name);

TEST(ObjKnownCounts, BunnyAndSuzanne) {
  // Hard-coded from `grep -c '^v '` and a corner count of the f lines.
  CLOUDFORGE_REQUIRE_DATA(bunny, "meshes/stanford-bunny.obj");
  const TriangleMesh mesh = read_obj(bunny);
  EXPECT_EQ(mesh.vertices.size(), 35947u);
  EXPECT_EQ(mesh.triangles.size(), 69451u);
  CLOUDFORGE_REQUIRE_DATA(suzanne, "meshes/suzanne.obj");
  const TriangleMesh monkey = read_obj(suzanne);
  EXPECT_EQ(monkey.vertices.size(), 507u);
  EXPECT_EQ(monkey.triangles.size(), 968u);  // 32 triangles + 468 quads
  EXPECT_EQ(monkey.vertex_normals.size(), 507u);
}

// Issue 11 #6: a file that is not OBJ (a PCD, a README, random bytes renamed .obj) is an error
// naming the first line that is no OBJ statement, not an empty mesh.
TEST(ObjBadInput, NonObjContentWithoutVerticesIsAnError) {
  const std::string pcd = "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nDATA ascii\n1 2 3\n";
  std::string msg = parse_error(pcd);
  EXPECT_NE(msg.find("mem.obj:2:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("not an OBJ file"), std::string::npos) << msg;
  EXPECT_NE(msg.find("VERSION"), std::string::npos) << msg;
  EXPECT_NE(parse_error("This project reads point clouds.\n\nSee docs/.\n"), "");
  std::mt19937 rng(11);
  std::string noise(4096, '\0');
  for (char& c : noise) c = static_cast<char>(rng());
  msg = parse_error(noise);
  EXPECT_NE(msg.find("not an OBJ file"), std::string::npos) << msg;
  EXPECT_EQ(msg.find('\x1b'), std::string::npos);  // the random bytes are printed escaped
}

TEST(ObjRead, OnlyObjStatementsWithoutVerticesIsAnEmptyMesh) {
  EXPECT_EQ(parse_error("# exported\nmtllib scene.mtl\no empty\ng group\nusemtl none\ns off\n"),
            "");
  EXPECT_TRUE(parse_text("").empty());
  // With vertices, an unknown statement is still ignored (vendor extensions exist).
  EXPECT_EQ(parse_text("v 1 2 3\nvendor_extension 7\n").vertices.size(), 1u);
}

// Issue 11: OBJ never writes `v nan nan nan`.
TEST(ObjWrite, NonFiniteVerticesAreLeftOutOrRefused) {
  TempDir dir;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  TriangleMesh mesh;
  mesh.vertices = {{nan, nan, nan}, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  mesh.triangles = {{1, 2, 3}};
  std::vector<std::string> notes;
  write_obj(dir.file("m.obj"), mesh, {.notes = [&](const std::string& n) { notes.push_back(n); }});
  const std::string text = test::read_bytes(dir.file("m.obj"));
  EXPECT_EQ(text.find("nan"), std::string::npos) << text;
  const TriangleMesh back = read_obj(dir.file("m.obj"));
  ASSERT_EQ(back.vertices.size(), 3u);
  EXPECT_EQ(back.triangles[0], (Triangle{0, 1, 2}));
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find("1 vertices"), std::string::npos) << notes[0];
  mesh.triangles = {{0, 2, 3}};  // a face on the NaN vertex cannot be written
  EXPECT_THROW(write_obj(dir.file("bad.obj"), mesh), InvalidArgument);
  EXPECT_FALSE(std::filesystem::exists(dir.file("bad.obj")));
}

// A byte-order mark (Windows editors write one) must not hide the first vertex.
TEST(ObjRead, ByteOrderMarkIsSkipped) {
  const TriangleMesh mesh = parse_text("\xef\xbb\xbfv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  EXPECT_EQ(mesh.vertices.size(), 3u);
  EXPECT_EQ(mesh.triangles.size(), 1u);
}
