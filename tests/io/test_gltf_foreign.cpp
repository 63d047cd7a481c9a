// glTF files we did not write: node transforms, strips, fans, points, sparse accessors,
// normalized attributes; and the JSON and GLB structure of what we write (required fields,
// POSITION min/max, byte lengths).
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cloudforge/io/gltf/gltf.hpp"
#include "io/gltf_test_files.hpp"
#include "support/meshes.hpp"
#include "support/test_support.hpp"

using namespace cloudforge;
using cloudforge::test::GltfBuilder;
using cloudforge::test::TempDir;
using nlohmann::json;

namespace {

GltfMesh parse_text(const std::string& text) {
  return parse_gltf(std::as_bytes(std::span(text.data(), text.size())), "foreign.gltf");
}

const std::vector<float> kSquare = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0};

Eigen::Vector3f face_normal(const TriangleMesh& m, std::size_t t) {
  const auto& f = m.triangles[t];
  return (m.vertices[f[1]] - m.vertices[f[0]])
      .cross(m.vertices[f[2]] - m.vertices[f[0]])
      .normalized();
}

}  // namespace

TEST(GltfForeign, NodeTransformsApplyToPositionsAndNormals) {
  GltfBuilder b;
  b.triangle_mesh(kSquare, {0, 1, 2, 2, 1, 3});
  b.primitive()["attributes"]["NORMAL"] =
      b.accessor(std::vector<float>{0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1}, 5126, "VEC3", 4);
  // Parent: translate (10, 0, 0); child: rotate 90 degrees about x, scale 2 in y.
  const double s = std::sqrt(0.5);
  b.doc["nodes"] = {{{"translation", {10, 0, 0}}, {"children", {1}}},
                    {{"mesh", 0}, {"rotation", {s, 0, 0, s}}, {"scale", {1, 2, 1}}}};
  const TriangleMesh m = parse_text(b.gltf()).mesh;
  ASSERT_EQ(m.vertices.size(), 4u);
  // (1, 1, 0) -> scale (1, 2, 0) -> rotate about x: (1, 0, 2) -> translate (11, 0, 2).
  EXPECT_NEAR((m.vertices[3] - Eigen::Vector3f(11, 0, 2)).norm(), 0.0f, 1e-6f);
  // The plane z = 0 becomes y = 0 with its normal +z turned to -y.
  EXPECT_NEAR((m.vertex_normals[0] - Eigen::Vector3f(0, -1, 0)).norm(), 0.0f, 1e-6f);
  EXPECT_NEAR((face_normal(m, 0) - Eigen::Vector3f(0, -1, 0)).norm(), 0.0f, 1e-6f);
}

TEST(GltfForeign, MirroringTransformReversesWinding) {
  GltfBuilder b;
  b.triangle_mesh(kSquare, {0, 1, 2});
  b.doc["nodes"][0]["scale"] = {1, 1, -1};
  const TriangleMesh plain = parse_text([&] {
                               GltfBuilder c;
                               c.triangle_mesh(kSquare, {0, 1, 2});
                               return c.gltf();
                             }())
                                 .mesh;
  const TriangleMesh mirrored = parse_text(b.gltf()).mesh;
  EXPECT_EQ(plain.triangles[0], (Triangle{0, 1, 2}));
  EXPECT_EQ(mirrored.triangles[0], (Triangle{0, 2, 1}));
  // Still counter-clockwise seen from where the (mirrored) +z normal points: -z.
  EXPECT_NEAR(face_normal(mirrored, 0).z(), -1.0f, 1e-6f);
}

TEST(GltfForeign, StripsAndFansBecomeTriangles) {
  GltfBuilder strip;
  strip.triangle_mesh(kSquare, {0, 1, 2, 3}, 5);
  const TriangleMesh s = parse_text(strip.gltf()).mesh;
  ASSERT_EQ(s.triangles.size(), 2u);
  EXPECT_EQ(s.triangles[0], (Triangle{0, 1, 2}));
  EXPECT_EQ(s.triangles[1], (Triangle{2, 1, 3}));  // odd triangles swap to keep the winding
  for (std::size_t t = 0; t < 2; ++t) EXPECT_NEAR(face_normal(s, t).z(), 1.0f, 1e-6f);
  GltfBuilder fan;
  fan.triangle_mesh(kSquare, {1, 3, 2, 0}, 6);
  const TriangleMesh f = parse_text(fan.gltf()).mesh;
  ASSERT_EQ(f.triangles.size(), 2u);
  EXPECT_EQ(f.triangles[1], (Triangle{1, 2, 0}));
  // A restart in a strip (a repeated index) drops the degenerate triangles.
  GltfBuilder restart;
  restart.triangle_mesh(kSquare, {0, 1, 2, 2, 3}, 5);
  EXPECT_EQ(parse_text(restart.gltf()).mesh.triangles.size(), 1u);
}

TEST(GltfForeign, PointsLinesAndSeveralPrimitivesMerge) {
  GltfBuilder b;
  b.triangle_mesh(kSquare, {0, 1, 2});
  json points = {
      {"attributes", {{"POSITION", b.accessor(std::vector<float>{5, 5, 5}, 5126, "VEC3", 1)}}},
      {"mode", 0}};
  json lines = {{"attributes", {{"POSITION", 0}}}, {"mode", 1}};
  b.doc["meshes"][0]["primitives"].push_back(points);
  b.doc["meshes"][0]["primitives"].push_back(lines);
  // The same mesh instanced twice, the second shifted.
  b.doc["nodes"] = {{{"mesh", 0}}, {{"mesh", 0}, {"translation", {0, 0, 1}}}};
  b.doc["scenes"] = {{{"nodes", {0, 1}}}};
  const TriangleMesh m = parse_text(b.gltf()).mesh;
  ASSERT_EQ(m.vertices.size(), 10u);  // (4 + 1) per instance, lines skipped
  EXPECT_EQ(m.triangles.size(), 2u);
  EXPECT_EQ(m.triangles[1], (Triangle{5, 6, 7}));
  EXPECT_EQ(m.vertices[9], Eigen::Vector3f(5, 5, 6));
  EXPECT_TRUE(m.vertex_normals.empty());
  const std::string text = b.gltf();
  const PointCloud cloud =
      parse_gltf_cloud(std::as_bytes(std::span(text.data(), text.size())), "c.gltf");
  EXPECT_EQ(cloud.size(), 10u);
  EXPECT_EQ(cloud.origin, Eigen::Vector3d::Zero());  // two different transforms: applied
}

TEST(GltfForeign, SparseAccessorsAndNormalizedAttributes) {
  GltfBuilder b;
  b.triangle_mesh(kSquare, {0, 1, 2});
  const int indices = b.view(std::vector<std::uint8_t>{3, 0, 0, 0});
  const int values = b.view(std::vector<float>{7, 8, 9});
  b.doc["accessors"][0]["sparse"] = {
      {"count", 1},
      {"indices", {{"bufferView", indices}, {"componentType", 5121}}},
      {"values", {{"bufferView", values}}}};
  // COLOR_0 as normalized unsigned shorts (VEC4: alpha dropped), TEXCOORD_0 as normalized bytes.
  const int color =
      b.accessor(std::vector<std::uint16_t>{65535, 0, 32768, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1},
                 5123, "VEC4", 4);
  b.doc["accessors"][static_cast<std::size_t>(color)]["normalized"] = true;
  const int uv = b.accessor(std::vector<std::uint8_t>{255, 0, 0, 255, 0, 0, 0, 0}, 5121, "VEC2", 4);
  b.doc["accessors"][static_cast<std::size_t>(uv)]["normalized"] = true;
  b.primitive()["attributes"]["COLOR_0"] = color;
  b.primitive()["attributes"]["TEXCOORD_0"] = uv;
  const TriangleMesh m = parse_text(b.gltf()).mesh;
  EXPECT_EQ(m.vertices[3], Eigen::Vector3f(7, 8, 9));
  EXPECT_EQ(m.vertices[1], Eigen::Vector3f(1, 0, 0));
  EXPECT_EQ(m.vertex_colors[0], (Rgb8{255, 0, 128}));
  ASSERT_EQ(m.triangle_uvs.size(), 3u);
  EXPECT_EQ(m.triangle_uvs[0], Eigen::Vector2f(1, 1));  // glTF (1, 0): top right -> v = 1
  EXPECT_EQ(m.triangle_uvs[1], Eigen::Vector2f(0, 0));
}

TEST(GltfForeign, WrittenJsonHasTheRequiredFields) {
  TempDir dir;
  TriangleMesh mesh = test::box_mesh({-1, -2, -3}, {4, 5, 6});
  mesh.vertex_colors.assign(mesh.vertices.size(), Rgb8{1, 2, 3});
  write_gltf(dir.file("box.gltf"), mesh);
  const json j = json::parse(test::read_bytes(dir.file("box.gltf")));
  EXPECT_EQ(j["asset"]["version"], "2.0");
  EXPECT_EQ(j["scene"], 0);
  const json& prim = j["meshes"][0]["primitives"][0];
  EXPECT_EQ(prim["mode"], 4);
  const json& pos = j["accessors"][prim["attributes"]["POSITION"].get<int>()];
  EXPECT_EQ(pos["min"], json({-1.0, -2.0, -3.0}));
  EXPECT_EQ(pos["max"], json({4.0, 5.0, 6.0}));
  EXPECT_EQ(pos["componentType"], 5126);
  const json& color = j["accessors"][prim["attributes"]["COLOR_0"].get<int>()];
  EXPECT_EQ(color["componentType"], 5121);
  EXPECT_EQ(color["normalized"], true);
  EXPECT_EQ(j["accessors"][prim["indices"].get<int>()]["componentType"], 5123);  // uint16: fits
  // The buffer: a base64 data URI whose decoded size is byteLength; every view inside it,
  // 4-byte aligned, and every accessor inside its view.
  const std::string uri = j["buffers"][0]["uri"];
  const std::string prefix = "data:application/octet-stream;base64,";
  ASSERT_EQ(uri.rfind(prefix, 0), 0u);
  const std::size_t digits = uri.size() - prefix.size();
  const std::size_t padding = uri.ends_with("==") ? 2 : uri.ends_with("=") ? 1 : 0;
  const std::size_t length = j["buffers"][0]["byteLength"];
  EXPECT_EQ(digits / 4 * 3 - padding, length);
  for (const json& v : j["bufferViews"]) {
    EXPECT_LE(v.value("byteOffset", 0u) + v["byteLength"].get<std::size_t>(), length);
    EXPECT_EQ(v.value("byteOffset", 0u) % 4, 0u);
  }
  for (const json& a : j["accessors"]) {
    const json& v = j["bufferViews"][a["bufferView"].get<int>()];
    const std::size_t size = a["componentType"] == 5126 || a["componentType"] == 5125 ? 4
                             : a["componentType"] == 5123                             ? 2
                                                                                      : 1;
    const std::size_t n = a["type"] == "SCALAR" ? 1
                          : a["type"] == "VEC2" ? 2
                          : a["type"] == "VEC3" ? 3
                                                : 4;
    const std::size_t stride = v.value("byteStride", size * n);
    EXPECT_LE(a.value("byteOffset", 0u) + (a["count"].get<std::size_t>() - 1) * stride + size * n,
              v["byteLength"].get<std::size_t>());
  }
}

TEST(GltfForeign, WrittenGlbHasConsistentChunkLengths) {
  TempDir dir;
  write_gltf(dir.file("s.glb"), test::icosphere(2, 1.0f));
  const std::string bytes = test::read_bytes(dir.file("s.glb"));
  auto u32 = [&](std::size_t at) {
    std::uint32_t v;
    std::memcpy(&v, bytes.data() + at, 4);
    return v;
  };
  ASSERT_GE(bytes.size(), 28u);
  EXPECT_EQ(bytes.substr(0, 4), "glTF");
  EXPECT_EQ(u32(4), 2u);
  EXPECT_EQ(u32(8), bytes.size());
  const std::uint32_t json_length = u32(12);
  EXPECT_EQ(bytes.substr(16, 4), "JSON");
  EXPECT_EQ(json_length % 4, 0u);
  const json j = json::parse(bytes.substr(20, json_length));
  const std::size_t bin_at = 20 + json_length;
  EXPECT_EQ(bytes.substr(bin_at + 4, 4), std::string("BIN\0", 4));
  EXPECT_GE(u32(bin_at), j["buffers"][0]["byteLength"].get<std::uint32_t>());
  EXPECT_EQ(bin_at + 8 + u32(bin_at), bytes.size());
  EXPECT_FALSE(j["buffers"][0].contains("uri"));
}
