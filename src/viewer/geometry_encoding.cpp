// Binary typed arrays for the browser (see geometry_encoding.hpp for the layout).
#include "cloudforge/viewer/geometry_encoding.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstring>
#include <limits>
#include <set>

#include "cloudforge/core/error.hpp"

namespace cloudforge::viewer {
namespace {

constexpr std::size_t kHeaderBytes = 16;

std::size_t aligned4(std::size_t bytes) {
  return (bytes + 3) & ~std::size_t{3};
}

// Where a field's per-point values live, looked up once per field rather than once per point:
// the cloud's intensity channel when it has one, else the extra field of that name.
class FieldSource {
 public:
  FieldSource(const PointCloud& cloud, const std::string& name)
      : intensity_(name == "intensity" && cloud.has_intensity() ? cloud.intensity.data() : nullptr),
        extra_(intensity_ ? nullptr : cloud.extra.find(name)) {}
  double operator()(std::size_t i) const {
    if (intensity_) return intensity_[i];
    return extra_ ? extra_->get(i) : std::numeric_limits<double>::quiet_NaN();
  }

 private:
  const float* intensity_;
  const Attribute* extra_;
};

void put_u32(std::byte* at, std::uint32_t value) {
  std::memcpy(at, &value, 4);
}

std::int8_t to_snorm8(float v) {
  if (!std::isfinite(v)) return 0;
  const float scaled = std::round(std::fmax(-1.0f, std::fmin(1.0f, v)) * 127.0f);
  return static_cast<std::int8_t>(scaled);
}

// A label field's distinct values: the smallest kMaxListedLabels listed, at most
// kMaxCountedLabels + 1 counted (a per-point id such as point_id would hold a set entry per point).
void collect_labels(const FieldSource& value, std::span<const std::uint32_t> indices,
                    ScalarField& field) {
  std::set<std::int64_t> seen;
  bool have_previous = false;
  std::int64_t previous = 0;
  for (std::uint32_t i : indices) {
    const double v = value(i);
    if (!std::isfinite(v)) continue;
    const auto label = static_cast<std::int64_t>(std::clamp(v, -9.2e18, 9.2e18));
    if (have_previous && label == previous) continue;  // neighbours mostly share their label
    have_previous = true;
    previous = label;
    seen.insert(label);
    if (seen.size() > kMaxCountedLabels) break;  // more than we count: the count says "more"
  }
  field.label_count = seen.size();
  for (std::int64_t label : seen) {
    if (field.labels.size() == kMaxListedLabels) break;
    field.labels.push_back(label);
  }
}

}  // namespace

bool is_label_field(std::string_view name, ScalarType type, std::size_t count) {
  if (count != 1 || is_floating(type)) return false;
  std::string lower(name);
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  static constexpr std::array<std::string_view, 5> kNames = {"cluster_id", "segment_id",
                                                             "classification", "class", "label"};
  if (std::find(kNames.begin(), kNames.end(), lower) != kNames.end()) return true;
  return lower.size() > 3 && lower.ends_with("_id");
}

PointLayout layout_of(const PointCloud& cloud, std::span<const std::uint32_t> indices) {
  PointLayout layout;
  layout.colors = cloud.has_colors();
  layout.normals = cloud.has_normals();
  std::vector<std::pair<std::string, bool>> names;  // name, is a label field
  if (cloud.has_intensity()) names.emplace_back("intensity", false);
  for (const auto& entry : cloud.extra) {
    // An extra named "intensity" (PLY, mesh vertices) is the field itself unless the cloud also
    // has the dedicated channel, which then wins (FieldSource reads it first).
    if (entry.attribute.count != 1) continue;
    if (entry.name == "intensity" && cloud.has_intensity()) continue;
    names.emplace_back(entry.name,
                       is_label_field(entry.name, entry.attribute.type, entry.attribute.count));
  }
  for (const auto& [name, label] : names) {
    ScalarField field{name, std::numeric_limits<double>::infinity(),
                      -std::numeric_limits<double>::infinity()};
    field.label = label;
    const FieldSource value(cloud, name);
    for (std::uint32_t i : indices) {
      const double v = value(i);
      if (!std::isfinite(v)) continue;
      field.min = std::fmin(field.min, v);
      field.max = std::fmax(field.max, v);
    }
    if (field.min > field.max) field.min = field.max = 0;  // no finite value at all
    if (field.label) collect_labels(value, indices, field);
    layout.fields.push_back(field);
  }
  return layout;
}

std::vector<std::byte> encode_points(const PointCloud& cloud,
                                     std::span<const std::uint32_t> indices,
                                     const PointLayout& layout) {
  std::vector<std::byte> blob(point_blob_size(indices.size(), layout));
  encode_points_into(cloud, indices, layout, blob);
  return blob;
}

void encode_points_into(const PointCloud& cloud, std::span<const std::uint32_t> indices,
                        const PointLayout& layout, std::span<std::byte> blob) {
  const std::size_t n = indices.size();
  if (n > std::numeric_limits<std::uint32_t>::max()) {
    throw InvalidArgument("points", "more than 2^32-1 points in one blob");
  }
  if (blob.size() != point_blob_size(n, layout)) {
    throw InvalidArgument("points", "blob buffer of the wrong size");
  }
  std::byte* at = blob.data();
  put_u32(at, kPointBlobMagic);
  put_u32(at + 4, kPointBlobVersion);
  put_u32(at + 8, static_cast<std::uint32_t>(n));
  put_u32(at + 12, (layout.colors ? 1u : 0u) | (layout.normals ? 2u : 0u));
  at += kHeaderBytes;
  for (std::uint32_t i : indices) {
    std::memcpy(at, cloud.points[i].data(), 12);
    at += 12;
  }
  if (layout.colors) {
    std::byte* start = at;
    for (std::uint32_t i : indices) {
      const Rgb8 c = cloud.colors[i];
      at[0] = std::byte{c.r}, at[1] = std::byte{c.g}, at[2] = std::byte{c.b};
      at += 3;
    }
    std::fill(at, start + aligned4(3 * n), std::byte{0});  // padding: same bytes every time
    at = start + aligned4(3 * n);
  }
  if (layout.normals) {
    std::byte* start = at;
    for (std::uint32_t i : indices) {
      for (int c = 0; c < 3; ++c) {
        at[c] = static_cast<std::byte>(to_snorm8(cloud.normals[i][c]));
      }
      at += 3;
    }
    std::fill(at, start + aligned4(3 * n), std::byte{0});  // padding: same bytes every time
    at = start + aligned4(3 * n);
  }
  for (const ScalarField& field : layout.fields) {
    const FieldSource value(cloud, field.name);
    for (std::uint32_t i : indices) {
      const float v = static_cast<float>(value(i));
      std::memcpy(at, &v, 4);
      at += 4;
    }
  }
}

std::vector<std::byte> encode_triangles(const std::vector<Triangle>& triangles) {
  std::vector<std::byte> blob(triangles.size() * sizeof(Triangle));
  static_assert(sizeof(Triangle) == 12, "triangles are three packed uint32");
  if (!triangles.empty()) std::memcpy(blob.data(), triangles.data(), blob.size());
  return blob;
}

std::vector<Eigen::Vector3f> decode_positions(std::span<const std::byte> blob) {
  if (blob.size() < kHeaderBytes) throw InvalidArgument("blob", "shorter than its header");
  std::uint32_t magic = 0, version = 0, count = 0;
  std::memcpy(&magic, blob.data(), 4);
  std::memcpy(&version, blob.data() + 4, 4);
  std::memcpy(&count, blob.data() + 8, 4);
  if (magic != kPointBlobMagic || version != kPointBlobVersion) {
    throw InvalidArgument("blob", "not a cloudforge point blob (version 1)");
  }
  if (blob.size() < kHeaderBytes + std::size_t{12} * count) {
    throw InvalidArgument("blob", "truncated: header says " + std::to_string(count) + " points");
  }
  std::vector<Eigen::Vector3f> points(count);
  for (std::size_t i = 0; i < count; ++i) {
    std::memcpy(points[i].data(), blob.data() + kHeaderBytes + 12 * i, 12);
  }
  return points;
}

}  // namespace cloudforge::viewer
