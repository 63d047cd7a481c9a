// Loading files for the viewer: every scalar field of the file is offered, whatever reader kept it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "cloudforge/io/io.hpp"
#include "cloudforge/viewer/layer_store.hpp"
#include "support/test_support.hpp"

namespace cloudforge::viewer {
namespace {

// A PLY mesh's intensity arrives as a vertex extra (not the cloud's intensity channel).
TEST(LayerStore, PlyIntensityIsOffered) {
  test::TempDir dir;
  TriangleMesh mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  mesh.triangles = {{0, 1, 2}, {1, 3, 2}};
  Attribute& intensity = mesh.vertex_extra.add("intensity", ScalarType::Float32, 1, 4);
  for (std::size_t i = 0; i < 4; ++i) intensity.set(i, 0, 10.0 + 5.0 * static_cast<double>(i));
  write_mesh(dir.file("quad.ply"), mesh);

  const auto layer = load_layer(dir.file("quad.ply"), "", kDefaultPointBudget);
  ASSERT_TRUE(layer->is_mesh);
  ASSERT_FALSE(layer->cloud.has_intensity());  // the case that used to drop the field
  ASSERT_EQ(layer->layout.fields.size(), 1u);
  EXPECT_EQ(layer->layout.fields[0].name, "intensity");
  EXPECT_DOUBLE_EQ(layer->layout.fields[0].min, 10.0);
  EXPECT_DOUBLE_EQ(layer->layout.fields[0].max, 25.0);
  EXPECT_EQ(layer->info["fields"][0]["name"], "intensity");
  // The blob carries it: header, positions, then one float per point.
  const std::size_t at = 16 + 12 * 4;
  ASSERT_EQ(layer->points_blob.size(), at + 4 * 4);
  for (std::size_t i = 0; i < 4; ++i) {
    float v = 0;
    std::memcpy(&v, layer->points_blob.data() + at + 4 * i, 4);
    EXPECT_EQ(v, static_cast<float>(10.0 + 5.0 * static_cast<double>(i))) << i;
  }
}

// A cloud with both the channel and an extra of that name offers the field once (the channel).
TEST(LayerStore, IntensityChannelAndExtraGiveOneField) {
  PointCloud cloud = test::random_cloud(10, 4);
  ASSERT_TRUE(cloud.has_intensity());
  cloud.extra.add("intensity", ScalarType::Float32, 1, cloud.size());
  std::vector<std::uint32_t> all(cloud.size());
  for (std::uint32_t i = 0; i < all.size(); ++i) all[i] = i;
  const PointLayout layout = layout_of(cloud, all);
  int count = 0;
  for (const ScalarField& f : layout.fields) count += f.name == "intensity";
  EXPECT_EQ(count, 1);
}

}  // namespace
}  // namespace cloudforge::viewer
