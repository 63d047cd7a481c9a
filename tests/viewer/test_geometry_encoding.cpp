// Binary payloads decode to exactly the coordinates, colours, normals and fields encoded.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numeric>

#include "cloudforge/core/error.hpp"
#include "cloudforge/viewer/geometry_encoding.hpp"
#include "support/test_support.hpp"

namespace cloudforge::viewer {
namespace {

std::uint32_t u32_at(const std::vector<std::byte>& blob, std::size_t offset) {
  std::uint32_t v = 0;
  std::memcpy(&v, blob.data() + offset, 4);
  return v;
}

TEST(GeometryEncoding, PositionsRoundTripBitForBit) {
  const PointCloud cloud = test::random_cloud(1001, 7);
  std::vector<std::uint32_t> all(cloud.size());
  std::iota(all.begin(), all.end(), 0u);
  const PointLayout layout = layout_of(cloud, all);
  const std::vector<std::byte> blob = encode_points(cloud, all, layout);
  const std::vector<Eigen::Vector3f> decoded = decode_positions(blob);
  ASSERT_EQ(decoded.size(), cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    ASSERT_EQ(std::memcmp(decoded[i].data(), cloud.points[i].data(), 12), 0) << "point " << i;
  }
}

TEST(GeometryEncoding, LayoutHoldsColoursNormalsAndFieldsInOrder) {
  const PointCloud cloud = test::random_cloud(5, 3);
  const std::vector<std::uint32_t> picked{4, 0, 2};
  const PointLayout layout = layout_of(cloud, picked);
  ASSERT_TRUE(layout.colors);
  ASSERT_TRUE(layout.normals);
  ASSERT_FALSE(layout.fields.empty());
  EXPECT_EQ(layout.fields[0].name, "intensity");
  const std::vector<std::byte> blob = encode_points(cloud, picked, layout);
  EXPECT_EQ(u32_at(blob, 0), kPointBlobMagic);
  EXPECT_EQ(u32_at(blob, 8), 3u);
  EXPECT_EQ(u32_at(blob, 12), 3u);  // colours and normals
  const std::size_t colors_at = 16 + 36, normals_at = colors_at + 12, fields_at = normals_at + 12;
  ASSERT_EQ(blob.size(), fields_at + layout.fields.size() * 12);
  for (std::size_t k = 0; k < picked.size(); ++k) {
    const std::uint32_t i = picked[k];
    EXPECT_EQ(std::to_integer<std::uint8_t>(blob[colors_at + 3 * k]), cloud.colors[i].r);
    EXPECT_EQ(std::to_integer<std::uint8_t>(blob[colors_at + 3 * k + 2]), cloud.colors[i].b);
    const auto nz =
        static_cast<std::int8_t>(std::to_integer<std::uint8_t>(blob[normals_at + 3 * k + 2]));
    EXPECT_NEAR(nz / 127.0, cloud.normals[i].z(), 1.0 / 127);
    float intensity = 0;
    std::memcpy(&intensity, blob.data() + fields_at + 4 * k, 4);
    EXPECT_EQ(intensity, cloud.intensity[i]);
  }
  EXPECT_LE(layout.fields[0].min, layout.fields[0].max);
}

TEST(GeometryEncoding, TrianglesAreRawUint32) {
  const std::vector<Triangle> triangles{{0, 1, 2}, {2, 3, 0}};
  const std::vector<std::byte> blob = encode_triangles(triangles);
  ASSERT_EQ(blob.size(), 24u);
  EXPECT_EQ(u32_at(blob, 12), 2u);
  EXPECT_EQ(u32_at(blob, 20), 0u);
}

TEST(GeometryEncoding, TruncatedBlobIsRejected) {
  const PointCloud cloud = test::random_cloud(10, 1, false);
  std::vector<std::uint32_t> all(10);
  std::iota(all.begin(), all.end(), 0u);
  std::vector<std::byte> blob = encode_points(cloud, all, layout_of(cloud, all));
  blob.resize(blob.size() - 1);
  EXPECT_THROW(decode_positions(blob), InvalidArgument);
  EXPECT_THROW(decode_positions(std::span<const std::byte>(blob.data(), 8)), InvalidArgument);
}

}  // namespace
}  // namespace cloudforge::viewer
