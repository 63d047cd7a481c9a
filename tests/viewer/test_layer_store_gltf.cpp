// The viewer opens the GLB files we write: through the layer loader and the server's open route.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cloudforge/io/gltf/gltf.hpp"
#include "support/meshes.hpp"
#include "viewer/server_fixture.hpp"

namespace cloudforge::viewer {
namespace {

TEST(LayerStoreGltf, GlbMeshLoadsWithItsTrianglesColoursAndFields) {
  test::TempDir dir;
  TriangleMesh mesh = test::icosphere(2, 1.5f);
  mesh.vertex_colors.assign(mesh.vertices.size(), Rgb8{200, 10, 20});
  Attribute& distance =
      mesh.vertex_extra.add("distance", ScalarType::Float32, 1, mesh.vertices.size());
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) distance.set(i, 0, 0.5);
  write_gltf(dir.file("sphere.glb"), mesh);

  const auto layer = load_layer(dir.file("sphere.glb"), "", kDefaultPointBudget);
  ASSERT_TRUE(layer->is_mesh);
  EXPECT_EQ(layer->triangles.size(), 320u);
  EXPECT_EQ(layer->cloud.size(), mesh.vertices.size());
  EXPECT_TRUE(layer->layout.colors);
  EXPECT_EQ(layer->info["format"], "gltf");
  EXPECT_EQ(layer->info["encoding"], "binary");
  EXPECT_EQ(layer->info["kind"], "mesh");
  ASSERT_EQ(layer->layout.fields.size(), 1u);
  EXPECT_EQ(layer->layout.fields[0].name, "distance");
  EXPECT_FALSE(layer->triangles_blob.empty());
}

TEST_F(ServerFixture, OpensAGlbUnderTheRoot) {
  start_serving_root();
  write_gltf((root / "sub" / "box.glb").string(), test::box_mesh({0, 0, 0}, {1, 2, 3}));
  const auto listing = nlohmann::json::parse(client->Get("/api/files?path=sub")->body);
  bool listed = false;
  for (const auto& f : listing["files"]) listed = listed || f["name"] == "box.glb";
  EXPECT_TRUE(listed);
  auto opened = client->Post("/api/open?path=sub/box.glb");
  ASSERT_TRUE(opened);
  ASSERT_EQ(opened->status, 200) << opened->body;
  const int id = nlohmann::json::parse(opened->body)["id"];
  const auto info =
      nlohmann::json::parse(client->Get("/api/layers/" + std::to_string(id) + "/info")->body);
  EXPECT_EQ(info["kind"], "mesh");
  EXPECT_EQ(info["triangles"], 12);
  auto triangles = client->Get("/api/layers/" + std::to_string(id) + "/triangles.bin");
  ASSERT_TRUE(triangles);
  EXPECT_EQ(triangles->status, 200);
}

}  // namespace
}  // namespace cloudforge::viewer
