// glTF/GLB writer and reader: exact round trips of meshes and clouds, UV seams, textures, the
// io layer's dispatch, and a real mesh from $CLOUDFORGE_DATA.
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/io/gltf/gltf.hpp"
#include "cloudforge/io/io.hpp"
#include "support/meshes.hpp"
#include "support/test_support.hpp"

using namespace cloudforge;
using cloudforge::test::TempDir;

namespace {

// A box with per-face UVs on a 1/256 grid (exact under glTF's v flip): every corner vertex
// has three UVs, so the writer must split it.
TriangleMesh textured_box() {
  TriangleMesh mesh = test::box_mesh({-1, -2, -3}, {1, 2, 3});
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> cell(0, 256);
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    for (int c = 0; c < 3; ++c) {
      mesh.triangle_uvs.emplace_back(static_cast<float>(cell(rng)) / 256.0f,
                                     static_cast<float>(cell(rng)) / 256.0f);
    }
  }
  mesh.vertex_normals = estimate_vertex_normals(mesh);
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    mesh.vertex_colors.push_back(
        {static_cast<std::uint8_t>(30 * i), 7, static_cast<std::uint8_t>(255 - i)});
  }
  // Not in name order: the reader must restore the written order.
  Attribute& distance =
      mesh.vertex_extra.add("distance", ScalarType::Float32, 1, mesh.vertices.size());
  Attribute& label = mesh.vertex_extra.add("a_label", ScalarType::UInt16, 1, mesh.vertices.size());
  Attribute& rgba = mesh.vertex_extra.add("weights", ScalarType::Int8, 4, mesh.vertices.size());
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    distance.set(i, 0, 0.001 * static_cast<double>(i) - 0.002);
    label.set(i, 0, 60000.0 + static_cast<double>(i));
    for (int c = 0; c < 4; ++c)
      rgba.set(i, static_cast<std::size_t>(c), -100.0 + static_cast<double>(c + i));
  }
  return mesh;
}

GltfTexture fake_png() {
  GltfTexture t{"image/png", {}};
  for (char c : std::string("\x89PNG\r\n\x1a\nnot really pixels"))
    t.bytes.push_back(static_cast<std::byte>(c));
  return t;
}

}  // namespace

TEST(Gltf, MeshRoundTripsExactlyInBothEncodings) {
  TempDir dir;
  const TriangleMesh mesh = textured_box();
  ASSERT_EQ(mesh.vertices.size(), 8u);
  for (const char* name : {"box.glb", "box.gltf"}) {
    SCOPED_TRACE(name);
    GltfWriteOptions textured;  // named: GCC 12 misreports designated options as uninitialized
    textured.texture = fake_png();
    write_gltf(dir.file(name), mesh, textured);
    FileDescription d;
    const GltfMesh back = read_gltf(dir.file(name), &d);
    EXPECT_TRUE(back.mesh.identical_to(mesh));
    ASSERT_TRUE(back.texture.has_value());
    EXPECT_EQ(*back.texture, fake_png());
    EXPECT_EQ(d.format, FileFormat::Gltf);
    EXPECT_EQ(d.encoding, std::string(name).ends_with(".glb") ? Encoding::Binary : Encoding::Ascii);
    EXPECT_EQ(d.version, "2.0");
    EXPECT_EQ(d.points, 8u);
    EXPECT_EQ(d.faces, 12u);
    // The io layer reads the same mesh (without the texture).
    EXPECT_TRUE(read_mesh(dir.file(name)).identical_to(mesh));
  }
}

TEST(Gltf, UvSeamsSplitVerticesOnlyWhereCornersDisagree) {
  TempDir dir;
  // Two triangles sharing an edge: the shared vertices agree on their UVs, except vertex 2.
  TriangleMesh mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
  mesh.triangle_uvs = {{0, 0}, {1, 0}, {1, 1}, {0, 0}, {0.5f, 0.5f}, {0, 1}};
  write_gltf(dir.file("seam.glb"), mesh);
  FileDescription d;
  // Read without the merge: 5 glTF vertices (vertex 2 twice) -> check through the cloud reader,
  // which also merges; so count the POSITION accessor through the description of a foreign read.
  const GltfMesh back = read_gltf(dir.file("seam.glb"), &d);
  EXPECT_TRUE(back.mesh.identical_to(mesh));
  bool has_split = false;
  for (const FieldInfo& f : d.fields) has_split = has_split || f.name == "_CLOUDFORGE_VERTEX";
  EXPECT_TRUE(has_split);
  // Consistent UVs: no split attribute at all.
  mesh.triangle_uvs[4] = {1, 1};
  write_gltf(dir.file("plain.glb"), mesh);
  read_gltf(dir.file("plain.glb"), &d);
  for (const FieldInfo& f : d.fields) EXPECT_NE(f.name, "_CLOUDFORGE_VERTEX");
}

TEST(Gltf, LargeMeshUsesUint32IndicesAndRoundTrips) {
  TempDir dir;
  const TriangleMesh mesh = test::square_grid_mesh(1.0f, 260);  // 261^2 > 65535 vertices
  ASSERT_GT(mesh.vertices.size(), 65535u);
  write_gltf(dir.file("grid.glb"), mesh);
  EXPECT_TRUE(read_gltf(dir.file("grid.glb")).mesh.identical_to(mesh));
  const TriangleMesh sphere = test::icosphere(3, 2.0f);
  write_mesh(dir.file("sphere.gltf"), sphere);
  EXPECT_TRUE(read_mesh(dir.file("sphere.gltf")).identical_to(sphere));
}

TEST(Gltf, MeshWithoutTrianglesIsPointsAndEmptyMeshIsEmpty) {
  TempDir dir;
  TriangleMesh points;
  points.vertices = {{1, 2, 3}, {4, 5, 6}};
  write_gltf(dir.file("p.glb"), points);
  EXPECT_TRUE(read_gltf(dir.file("p.glb")).mesh.identical_to(points));
  write_gltf(dir.file("e.glb"), TriangleMesh{});
  EXPECT_TRUE(read_gltf(dir.file("e.glb")).mesh.empty());
}

TEST(Gltf, CloudRoundTripsWithIntensityFieldsAndOrigin) {
  TempDir dir;
  PointCloud cloud = test::random_cloud(500, 3);
  cloud.extra.remove("hist");  // float64: glTF has no double (tested below)
  cloud.origin = {500000.0, 4100000.0, 12.5};
  write_point_cloud(dir.file("c.glb"), cloud);
  const PointCloud back = read_point_cloud(dir.file("c.glb"));
  EXPECT_TRUE(back.identical_to(cloud));
  EXPECT_EQ(back.origin, cloud.origin);
}

TEST(Gltf, CloudLeavesOutNanPointsAndConvertsDoublesWithNotes) {
  TempDir dir;
  PointCloud cloud = test::random_cloud(10, 4);
  cloud.points[3] = Eigen::Vector3f::Constant(NAN);
  std::vector<std::string> notes;
  write_gltf(dir.file("c.gltf"), cloud,
             {.notes = [&](const std::string& n) { notes.push_back(n); }});
  const PointCloud back = read_gltf_cloud(dir.file("c.gltf"));
  EXPECT_EQ(back.size(), 9u);
  ASSERT_NE(back.extra.find("hist"), nullptr);
  EXPECT_EQ(back.extra.find("hist")->type, ScalarType::Float32);
  EXPECT_FLOAT_EQ(static_cast<float>(back.extra.find("hist")->get(3, 1)),
                  static_cast<float>(cloud.extra.find("hist")->get(4, 1)));
  ASSERT_EQ(notes.size(), 2u);
  EXPECT_NE(notes[0].find("1 points with non-finite"), std::string::npos);
  EXPECT_NE(notes[1].find("hist is written as float"), std::string::npos);
}

TEST(Gltf, BadOptionsAndMeshesThrowInvalidArgument) {
  TempDir dir;
  TriangleMesh mesh = test::box_mesh({0, 0, 0}, {1, 1, 1});
  EXPECT_THROW(write_gltf(dir.file("x.glb"), mesh, {.encoding = Encoding::Compressed}),
               InvalidArgument);
  EXPECT_THROW(write_mesh(dir.file("x.glb"), mesh, {.encoding = Encoding::BinaryBigEndian}),
               InvalidArgument);
  GltfWriteOptions gif;
  gif.texture = GltfTexture{"image/gif", {}};
  EXPECT_THROW(write_gltf(dir.file("x.glb"), mesh, gif), InvalidArgument);
  // A NaN vertex: refused, and the existing file is left as it was (atomic write).
  write_gltf(dir.file("keep.glb"), mesh);
  const std::string before = test::read_bytes(dir.file("keep.glb"));
  mesh.vertices[2].x() = NAN;
  try {
    write_gltf(dir.file("keep.glb"), mesh);
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.option(), "vertices");
  }
  EXPECT_EQ(test::read_bytes(dir.file("keep.glb")), before);
  mesh.triangles[0][1] = 99;
  EXPECT_THROW(write_gltf(dir.file("x.glb"), mesh), InvalidArgument);
}

// A reconstruction keeps a cloud's NaN points as unused vertices: they are left out with a note,
// the faces renumbered onto the same positions.
TEST(Gltf, UnusedNonFiniteVerticesAreLeftOutWithANote) {
  TempDir dir;
  const TriangleMesh box = test::box_mesh({0, 0, 0}, {1, 1, 1});
  TriangleMesh mesh = box;
  mesh.vertices.insert(mesh.vertices.begin(), Eigen::Vector3f(NAN, 0, 0));
  for (Triangle& t : mesh.triangles) {
    for (std::uint32_t& v : t) ++v;
  }
  std::vector<std::string> notes;
  GltfWriteOptions o;
  o.notes = [&](const std::string& n) { notes.push_back(n); };
  write_gltf(dir.file("m.glb"), mesh, o);
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find("1 unused vertices with non-finite coordinates"), std::string::npos);
  const TriangleMesh back = read_gltf(dir.file("m.glb")).mesh;
  EXPECT_EQ(back.vertices, box.vertices);
  EXPECT_EQ(back.triangles, box.triangles);
}

TEST(Gltf, UntexturedMeshDropsTheTextureWithANote) {
  TempDir dir;
  std::string told;
  GltfWriteOptions options;
  options.notes = [&](const std::string& n) { told = n; };
  options.texture = fake_png();
  write_gltf(dir.file("t.glb"), test::box_mesh({0, 0, 0}, {1, 1, 1}), options);
  EXPECT_NE(told.find("no UVs"), std::string::npos);
  EXPECT_FALSE(read_gltf(dir.file("t.glb")).texture.has_value());
}

TEST(Gltf, TextureFilesAreRecognizedByTheirBytes) {
  TempDir dir;
  test::write_bytes(dir.file("a.png"), "\x89PNG\r\n\x1a\nxx");
  test::write_bytes(dir.file("b.jpg"), "\xff\xd8\xff\xe0xx");
  test::write_bytes(dir.file("c.png"), "GIF89a");
  EXPECT_EQ(read_texture_file(dir.file("a.png")).mime_type, "image/png");
  EXPECT_EQ(read_texture_file(dir.file("b.jpg")).mime_type, "image/jpeg");
  EXPECT_THROW(read_texture_file(dir.file("c.png")), IoError);
}

TEST(Gltf, FormatDetectionByExtensionAndMagic) {
  TempDir dir;
  write_gltf(dir.file("m.glb"), test::box_mesh({0, 0, 0}, {1, 1, 1}));
  EXPECT_EQ(detect_format(dir.file("m.glb")), FileFormat::Gltf);
  EXPECT_EQ(format_from_extension("X.GLTF"), FileFormat::Gltf);
  EXPECT_TRUE(holds_mesh(dir.file("m.glb")));
  test::write_bytes(dir.file("m.ply"), test::read_bytes(dir.file("m.glb")));
  EXPECT_THROW(detect_format(dir.file("m.ply")), IoError);
  test::write_bytes(dir.file("n.glb"), "{\"asset\": {\"version\": \"2.0\"}}");
  EXPECT_THROW(detect_format(dir.file("n.glb")), IoError);
}

TEST(Gltf, RealMeshRoundTrips) {
  CLOUDFORGE_REQUIRE_DATA(path, "meshes/spot.obj");
  TempDir dir;
  const TriangleMesh mesh = read_mesh(path);
  ASSERT_GT(mesh.triangles.size(), 1000u);
  write_mesh(dir.file("spot.glb"), mesh);
  const TriangleMesh back = read_mesh(dir.file("spot.glb"));
  EXPECT_EQ(back.vertices.size(), mesh.vertices.size());
  EXPECT_EQ(back.triangles, mesh.triangles);
  EXPECT_EQ(back.vertex_normals.size(), mesh.vertex_normals.size());
  EXPECT_EQ(back.triangle_uvs.size(), mesh.triangle_uvs.size());
  EXPECT_TRUE(back.vertices == mesh.vertices);
  // UVs: exact where 1 - v is, within one float step of 1 otherwise.
  for (std::size_t i = 0; i < mesh.triangle_uvs.size(); ++i) {
    ASSERT_EQ(back.triangle_uvs[i].x(), mesh.triangle_uvs[i].x());
    ASSERT_NEAR(back.triangle_uvs[i].y(), mesh.triangle_uvs[i].y(), 6e-8);
  }
}
