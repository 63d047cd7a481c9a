#pragma once
// Geometry as binary typed arrays for the browser: one self-describing little-endian blob per
// point set (the whole cloud or one LOD node) and a plain uint32 array for triangles.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/triangle_mesh.hpp"

namespace cloudforge::viewer {

constexpr std::size_t kMaxListedLabels = 256;     // label values listed in the layer info
constexpr std::size_t kMaxCountedLabels = 65536;  // distinct labels counted exactly

// A scalar field the viewer can colour by: intensity or a one-value-per-point extra attribute.
struct ScalarField {
  std::string name;
  double min = 0, max = 0;  // over finite values of the points sent
  bool label = false;       // categories (is_label_field): a palette colour per value, no ramp
  std::vector<std::int64_t> labels;  // a label field's distinct values, ascending, at most
                                     // kMaxListedLabels (the smallest counted, -1 first)
  std::size_t label_count = 0;       // distinct values; kMaxCountedLabels + 1 means more
};

// True for a field of categories rather than a quantity: one integer value per point and the
// name (any case) cluster_id, segment_id, classification, class, label or ending in _id. Both
// are needed: an integer "ring" or "return_number" is a quantity, a float "label" may be a score.
bool is_label_field(std::string_view name, ScalarType type, std::size_t count);

// What a point blob holds, in order after the 16-byte header ("CFPT", version, count, flags):
// positions float32 x 3n; colours uint8 x 3n (flag 1); normals int8 x 3n scaled by 127, NaN as 0
// (flag 2); then one float32 x n array per field. Every section starts 4-byte aligned.
struct PointLayout {
  bool colors = false;
  bool normals = false;
  std::vector<ScalarField> fields;
};

constexpr std::uint32_t kPointBlobMagic = 0x54504643u;  // "CFPT" read as little-endian bytes
constexpr std::uint32_t kPointBlobVersion = 1;

// The layout for `cloud`: every present array; fields are intensity then each extra attribute
// with one value per point (multi-valued descriptors such as FPFH are not colourable).
PointLayout layout_of(const PointCloud& cloud, std::span<const std::uint32_t> indices);

// Bytes of the blob of n points with `layout`.
inline std::size_t point_blob_size(std::size_t n, const PointLayout& layout) {
  const std::size_t bytes3 = (3 * n + 3) & ~std::size_t{3};
  return 16 + 12 * n + (layout.colors ? bytes3 : 0) + (layout.normals ? bytes3 : 0) +
         layout.fields.size() * 4 * n;
}

// The points at `indices` (in that order) encoded as described by `layout`. O(n * fields).
std::vector<std::byte> encode_points(const PointCloud& cloud,
                                     std::span<const std::uint32_t> indices,
                                     const PointLayout& layout);
// The same into `out`, which holds point_blob_size(indices.size(), layout) bytes.
void encode_points_into(const PointCloud& cloud, std::span<const std::uint32_t> indices,
                        const PointLayout& layout, std::span<std::byte> out);

// The triangles as uint32 x 3t.
std::vector<std::byte> encode_triangles(const std::vector<Triangle>& triangles);

// Decodes the positions of a blob (for tests and tools); throws InvalidArgument when the blob is
// truncated or its header is wrong.
std::vector<Eigen::Vector3f> decode_positions(std::span<const std::byte> blob);

}  // namespace cloudforge::viewer
