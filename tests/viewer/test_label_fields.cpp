// Label fields (cluster_id, segment_id, classification, ...) in the layer info: the flag, the
// distinct values the legend lists and their count, and the page's first colour mode.
#include <gtest/gtest.h>

#include <numeric>

#include "cloudforge/io/io.hpp"
#include "cloudforge/viewer/layer_store.hpp"
#include "support/test_support.hpp"
#include "viewer/server_fixture.hpp"

namespace cloudforge::viewer {
namespace {

using nlohmann::json;

const json* field_named(const json& info, const std::string& name) {
  for (const json& f : info["fields"]) {
    if (f["name"] == name) return &f;
  }
  return nullptr;
}

TEST(LabelFields, TheRuleNeedsAnIntegerScalarAndALabelName) {
  EXPECT_TRUE(is_label_field("cluster_id", ScalarType::Int32, 1));
  EXPECT_TRUE(is_label_field("segment_id", ScalarType::UInt16, 1));
  EXPECT_TRUE(is_label_field("Classification", ScalarType::UInt8, 1));  // LAS spelling
  EXPECT_TRUE(is_label_field("label", ScalarType::Int64, 1));
  EXPECT_TRUE(is_label_field("class", ScalarType::UInt32, 1));
  EXPECT_TRUE(is_label_field("instance_id", ScalarType::Int32, 1));
  EXPECT_FALSE(is_label_field("cluster_id", ScalarType::Float32, 1));  // a float: a quantity
  EXPECT_FALSE(is_label_field("label", ScalarType::Float64, 1));
  EXPECT_FALSE(is_label_field("cluster_id", ScalarType::Int32, 3));  // not one value per point
  EXPECT_FALSE(is_label_field("ring", ScalarType::UInt16, 1));
  EXPECT_FALSE(is_label_field("intensity", ScalarType::UInt16, 1));
  EXPECT_FALSE(is_label_field("_id", ScalarType::Int32, 1));  // a suffix with no name
  EXPECT_FALSE(is_label_field("labels", ScalarType::Int32, 1));
}

// A PCD as a clustering writes it: int32 cluster_id with -1 for noise, beside fields that are not
// labels (a float score, an integer ring).
TEST(LabelFields, TheLayerInfoMarksLabelsAndListsTheirValues) {
  test::TempDir dir;
  PointCloud cloud;
  const std::vector<int> ids = {2, 2, -1, 0, 0, 7, 2, -1, 0, 5};
  for (std::size_t i = 0; i < ids.size(); ++i) {
    cloud.points.emplace_back(static_cast<float>(i), 0.0f, 0.0f);
  }
  cloud.set_unorganized();
  Attribute& cluster = cloud.extra.add("cluster_id", ScalarType::Int32, 1, ids.size());
  Attribute& score = cloud.extra.add("label", ScalarType::Float32, 1, ids.size());
  Attribute& ring = cloud.extra.add("ring", ScalarType::UInt16, 1, ids.size());
  for (std::size_t i = 0; i < ids.size(); ++i) {
    cluster.set(i, 0, ids[i]);
    score.set(i, 0, 0.1 * static_cast<double>(i));
    ring.set(i, 0, static_cast<double>(i % 3));
  }
  write_point_cloud(dir.file("clusters.pcd"), cloud);

  const auto layer = load_layer(dir.file("clusters.pcd"), "", kDefaultPointBudget);
  const json* c = field_named(layer->info, "cluster_id");
  ASSERT_NE(c, nullptr) << layer->info.dump();
  EXPECT_EQ((*c)["label"], true);
  EXPECT_EQ((*c)["labels"], json::parse("[-1, 0, 2, 5, 7]"));
  EXPECT_EQ((*c)["label_count"], 5);
  EXPECT_EQ((*c)["label_count_capped"], false);
  EXPECT_EQ((*c)["min"], -1.0);
  EXPECT_EQ((*c)["max"], 7.0);
  for (const char* name : {"label", "ring"}) {
    const json* f = field_named(layer->info, name);
    ASSERT_NE(f, nullptr) << name;
    EXPECT_FALSE(f->contains("label")) << name << ": " << f->dump();
  }
}

// A per-point id (a *_id field with one value per point) lists the smallest values and says the
// count is capped, instead of holding a set as large as the cloud.
TEST(LabelFields, ManyDistinctValuesAreListedAndCountedUpToACap) {
  const std::size_t n = kMaxCountedLabels + 100;
  PointCloud cloud;
  cloud.points.assign(n, Eigen::Vector3f::Zero());
  cloud.set_unorganized();
  Attribute& id = cloud.extra.add("point_id", ScalarType::Int32, 1, n);
  for (std::size_t i = 0; i < n; ++i) id.set(i, 0, static_cast<double>(n - 1 - i));  // descending
  std::vector<std::uint32_t> all(n);
  std::iota(all.begin(), all.end(), 0u);
  const PointLayout layout = layout_of(cloud, all);
  ASSERT_EQ(layout.fields.size(), 1u);
  const ScalarField& f = layout.fields[0];
  EXPECT_TRUE(f.label);
  EXPECT_EQ(f.label_count, kMaxCountedLabels + 1);
  ASSERT_EQ(f.labels.size(), kMaxListedLabels);
  // The scan stops at the cap: the values seen are the largest ones (the cloud is descending).
  EXPECT_EQ(f.labels.front(), static_cast<std::int64_t>(n - 1 - kMaxCountedLabels));
  EXPECT_TRUE(std::is_sorted(f.labels.begin(), f.labels.end()));
}

TEST(LabelFields, ColorModesTheServerTakes) {
  for (const char* mode : {"", "auto", "rgb", "height", "normal", "solid", "field:cluster_id"}) {
    EXPECT_TRUE(is_color_mode(mode)) << mode;
  }
  for (const char* mode : {"field:", "cluster_id", "RGB", "ramp"}) {
    EXPECT_FALSE(is_color_mode(mode)) << mode;
  }
}

TEST_F(ServerFixture, ConfigCarriesTheFirstColourMode) {
  ServerOptions options;
  options.color_mode = "field:cluster_id";
  start(options);
  auto res = client->Get("/api/config");
  ASSERT_TRUE(res);
  EXPECT_EQ(json::parse(res->body)["color_mode"], "field:cluster_id");
}

TEST_F(ServerFixture, ConfigSaysAutoWithoutAColourMode) {
  start({});
  auto res = client->Get("/api/config");
  ASSERT_TRUE(res);
  EXPECT_EQ(json::parse(res->body)["color_mode"], "auto");
}

TEST_F(ServerFixture, AMalformedColourModeIsRefusedAtStart) {
  ServerOptions options;
  options.color_mode = "field:";
  EXPECT_THROW(start(options), InvalidArgument);
}

}  // namespace
}  // namespace cloudforge::viewer
