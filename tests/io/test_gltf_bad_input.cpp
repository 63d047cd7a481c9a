// glTF reader on hostile files: one hand-built file per check, each an IoError naming the file
// and what was wrong; and external URIs that try to leave the file's folder.
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/io/gltf/gltf.hpp"
#include "io/gltf_test_files.hpp"
#include "support/test_support.hpp"

using namespace cloudforge;
using cloudforge::test::GltfBuilder;
using cloudforge::test::TempDir;

namespace {

const std::vector<float> kTriangle = {0, 0, 0, 1, 0, 0, 0, 1, 0};

GltfBuilder triangle() {
  GltfBuilder b;
  b.triangle_mesh(kTriangle, {0, 1, 2});
  return b;
}

// The message of reading `text` (as .gltf from memory), or "" when it reads.
std::string error_of(const std::string& text) {
  try {
    parse_gltf(std::as_bytes(std::span(text.data(), text.size())), "bad.gltf");
  } catch (const IoError& e) {
    EXPECT_EQ(e.file(), "bad.gltf");
    return e.what();
  }
  return "";
}

#define EXPECT_GLTF_ERROR(builder, fragment)                         \
  do {                                                               \
    const std::string message = error_of((builder).gltf());          \
    EXPECT_NE(message.find(fragment), std::string::npos) << message; \
    const std::string binary = error_of((builder).glb());            \
    EXPECT_NE(binary.find(fragment), std::string::npos) << binary;   \
  } while (0)

}  // namespace

TEST(GltfBadInput, TheValidBaseFileReads) {
  const GltfBuilder b = triangle();
  for (const std::string& text : {b.gltf(), b.glb()}) {
    const GltfMesh m = parse_gltf(std::as_bytes(std::span(text.data(), text.size())), "ok.gltf");
    ASSERT_EQ(m.mesh.triangles.size(), 1u);
    EXPECT_EQ(m.mesh.vertices[1], Eigen::Vector3f(1, 0, 0));
  }
}

TEST(GltfBadInput, AccessorCountPastItsView) {
  GltfBuilder b = triangle();
  b.doc["accessors"][0]["count"] = 4;
  EXPECT_GLTF_ERROR(b, "do not fit in its buffer view");
}

TEST(GltfBadInput, AccessorOffsetPastItsView) {
  GltfBuilder b = triangle();
  b.doc["accessors"][0]["byteOffset"] = 4;
  EXPECT_GLTF_ERROR(b, "do not fit in its buffer view");
}

TEST(GltfBadInput, ViewPastItsBuffer) {
  GltfBuilder b = triangle();
  b.doc["bufferViews"][0]["byteLength"] = 400;
  EXPECT_GLTF_ERROR(b, "runs past the end of its buffer");
}

TEST(GltfBadInput, StrideSmallerThanAnElement) {
  GltfBuilder b = triangle();
  b.doc["bufferViews"][0]["byteStride"] = 4;
  EXPECT_GLTF_ERROR(b, "smaller than one element");
}

TEST(GltfBadInput, MissingAccessorViewAndBuffer) {
  GltfBuilder b = triangle();
  b.primitive()["attributes"]["POSITION"] = 7;
  EXPECT_GLTF_ERROR(b, "accessor 7 does not exist");
  b = triangle();
  b.doc["accessors"][0]["bufferView"] = 9;
  EXPECT_GLTF_ERROR(b, "buffer view 9 does not exist");
}

TEST(GltfBadInput, WrongComponentTypeOrType) {
  GltfBuilder b = triangle();
  b.doc["accessors"][0]["componentType"] = 5130;  // double: not glTF 2.0
  EXPECT_GLTF_ERROR(b, "not one of glTF's");
  b = triangle();
  b.doc["accessors"][0]["type"] = "VEC2";
  EXPECT_GLTF_ERROR(b, "has 2 components; expected 3");
  b = triangle();
  b.doc["accessors"][1]["componentType"] = 5122;  // signed short indices
  EXPECT_GLTF_ERROR(b, "indices must be unsigned");
}

TEST(GltfBadInput, IndexNotBelowTheVertexCount) {
  GltfBuilder b;
  b.triangle_mesh(kTriangle, {0, 1, 3});
  EXPECT_GLTF_ERROR(b, "index 3 (entry 2) is not below its vertex count 3");
}

TEST(GltfBadInput, TriangleIndicesNotAMultipleOfThree) {
  GltfBuilder b;
  b.triangle_mesh(kTriangle, {0, 1, 2, 0});
  EXPECT_GLTF_ERROR(b, "not a multiple of 3");
}

TEST(GltfBadInput, AttributeCountsDisagree) {
  GltfBuilder b = triangle();
  b.primitive()["attributes"]["NORMAL"] =
      b.accessor(std::vector<float>{0, 0, 1, 0, 0, 1}, 5126, "VEC3", 2);
  EXPECT_GLTF_ERROR(b, "NORMAL has 2 elements, POSITION 3");
}

TEST(GltfBadInput, UnknownModeAndMissingPosition) {
  GltfBuilder b = triangle();
  b.primitive()["mode"] = 9;
  EXPECT_GLTF_ERROR(b, "unknown mode 9");
  b = triangle();
  b.primitive()["attributes"] = {{"NORMAL", 0}};
  EXPECT_GLTF_ERROR(b, "has no POSITION attribute");
}

TEST(GltfBadInput, NodeCyclesAndMissingNodes) {
  GltfBuilder b = triangle();
  b.doc["nodes"][0]["children"] = {0};
  EXPECT_GLTF_ERROR(b, "node 0 is reached twice");
  b = triangle();
  b.doc["nodes"][0]["children"] = {5};
  EXPECT_GLTF_ERROR(b, "node 5 does not exist");
  b = triangle();
  b.doc["nodes"][0]["mesh"] = 3;
  EXPECT_GLTF_ERROR(b, "names mesh 3, which does not exist");
  b = triangle();
  b.doc["scene"] = 2;
  EXPECT_GLTF_ERROR(b, "scene 2 does not exist");
}

TEST(GltfBadInput, BadTransforms) {
  GltfBuilder b = triangle();
  b.doc["nodes"][0]["rotation"] = {0, 0, 0, 0};
  EXPECT_GLTF_ERROR(b, "zero quaternion");
  b = triangle();
  b.doc["nodes"][0]["matrix"] = {1, 0, 0};
  EXPECT_GLTF_ERROR(b, "matrix needs 16 values");
}

TEST(GltfBadInput, SparseIndexOutOfRange) {
  GltfBuilder b = triangle();
  const int indices = b.view(std::vector<std::uint16_t>{5, 0});
  const int values = b.view(std::vector<float>{9, 9, 9});
  b.doc["accessors"][0]["sparse"] = {
      {"count", 1},
      {"indices", {{"bufferView", indices}, {"componentType", 5123}}},
      {"values", {{"bufferView", values}}}};
  EXPECT_GLTF_ERROR(b, "sparse index 5 is not below the accessor's count 3");
}

TEST(GltfBadInput, HugeCountWithoutABufferIsRefused) {
  GltfBuilder b = triangle();
  b.doc["accessors"].push_back({{"componentType", 5126}, {"type", "VEC3"}, {"count", 2000000000}});
  b.primitive()["attributes"]["POSITION"] = 2;
  EXPECT_GLTF_ERROR(b, "more elements than it could hold");
}

TEST(GltfBadInput, NotGltfAtAll) {
  EXPECT_NE(error_of("").find("not a valid glTF file"), std::string::npos);
  EXPECT_NE(error_of("{\"asset\": 3").find("not a valid glTF file"), std::string::npos);
  const std::string glb = triangle().glb();
  EXPECT_NE(error_of(glb.substr(0, glb.size() / 2)).find("not a valid glTF file"),
            std::string::npos);
  // A GLB whose declared length runs past the data.
  std::string longer = glb;
  longer[8] = '\x7f';
  EXPECT_NE(error_of(longer).find("not a valid glTF file"), std::string::npos);
}

TEST(GltfBadInput, ExternalBuffersOnlyFromTheFilesFolder) {
  TempDir dir;
  std::filesystem::create_directory(dir.path() / "model");
  GltfBuilder b = triangle();
  std::string bin(b.bin.begin(), b.bin.end());
  test::write_bytes(dir.file("model/tri.bin"), bin);
  test::write_bytes(dir.file("outside.bin"), bin);
  auto with_uri = [&](const std::string& uri) {
    nlohmann::json j = b.doc;
    j["buffers"] = {{{"byteLength", bin.size()}, {"uri", uri}}};
    test::write_bytes(dir.file("model/m.gltf"), j.dump());
    return dir.file("model/m.gltf");
  };
  EXPECT_EQ(read_gltf(with_uri("tri.bin")).mesh.triangles.size(), 1u);  // beside it: fine
  for (const std::string& uri : {std::string("../outside.bin"), dir.file("outside.bin"),
                                 std::string("%2e%2e/outside.bin"), std::string("/etc/passwd")}) {
    SCOPED_TRACE(uri);
    EXPECT_THROW(read_gltf(with_uri(uri)), IoError);
  }
  // From memory no external file is read at all.
  const std::string text = test::read_bytes(with_uri("tri.bin"));
  EXPECT_NE(error_of(text).find("not a valid glTF file"), std::string::npos);
}

// tinygltf converts `extras` recursively: 100000 nested arrays would overflow the stack, so the
// reader refuses JSON nested deeper than 256 levels before parsing, in a .gltf and in a GLB.
TEST(GltfBadInput, DeeplyNestedJsonIsRefusedBeforeParsing) {
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  std::string text = triangle().gltf();
  text.insert(text.find('{') + 1, "\"extras\": " + deep + ", ");
  EXPECT_NE(error_of(text).find("nested deeper than 256 levels"), std::string::npos);
  std::string glb = "glTF";
  const auto u32 = [&glb](std::uint32_t v) {
    for (int i = 0; i < 4; ++i) glb.push_back(static_cast<char>(v >> (8 * i) & 0xFF));
  };
  while (text.size() % 4) text.push_back(' ');
  u32(2);
  u32(static_cast<std::uint32_t>(20 + text.size()));
  u32(static_cast<std::uint32_t>(text.size()));
  glb += "JSON" + text;
  EXPECT_NE(error_of(glb).find("nested deeper than 256 levels"), std::string::npos);
  // Brackets inside strings do not count.
  std::string quoted = triangle().gltf();
  quoted.insert(quoted.find('{') + 1, "\"extras\": \"" + std::string(1000, '[') + "\", ");
  EXPECT_EQ(error_of(quoted), "");
}
