#include "cloudforge/segmentation/cluster_labels.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "cloudforge/core/error.hpp"
#include "segmentation/radius_pass.hpp"

namespace cloudforge {

std::vector<std::vector<std::size_t>> cluster_indices_from_labels(
    std::span<const std::int32_t> labels) {
  std::int32_t top = -1;
  for (const std::int32_t l : labels) {
    if (l < -1) throw InvalidArgument("labels", "must be >= -1 (-1 = no cluster)");
    top = std::max(top, l);
  }
  std::vector<std::size_t> counts(static_cast<std::size_t>(top + 1), 0);
  for (const std::int32_t l : labels) {
    if (l >= 0) ++counts[static_cast<std::size_t>(l)];
  }
  std::vector<std::vector<std::size_t>> out(counts.size());
  for (std::size_t c = 0; c < counts.size(); ++c) out[c].reserve(counts[c]);
  for (std::size_t i = 0; i < labels.size(); ++i) {
    if (labels[i] >= 0) out[static_cast<std::size_t>(labels[i])].push_back(i);
  }
  return out;
}

void add_cluster_labels(PointCloud& cloud, std::span<const std::int32_t> labels,
                        std::string_view field) {
  if (field.empty()) throw InvalidArgument("field", "must name the label field");
  if (labels.size() != cloud.size()) {
    throw InvalidArgument("labels", "must hold one label per point (" +
                                        std::to_string(labels.size()) + " labels, " +
                                        std::to_string(cloud.size()) + " points)");
  }
  Attribute& a = cloud.extra.add(field, ScalarType::Int32, 1, cloud.size());
  std::copy(labels.begin(), labels.end(), a.as<std::int32_t>().begin());
}

namespace segmentation::detail {

float checked_radius(double radius, const char* name) {
  const auto r = static_cast<float>(radius);
  if (!std::isfinite(radius) || !(r > 0) || !std::isfinite(r)) {
    // The searches run in float: 1e300 or 1e-300 are finite doubles but no float distance.
    throw InvalidArgument(name, "must be a distance > 0 metres within float range (1e-38 .. 3e38)");
  }
  return r;
}

void check_cloud_size(std::size_t n) {
  if (n == 0) throw InvalidArgument("cloud", "is empty: there is nothing to segment");
  if (n >= 0x7fffffffu) throw InvalidArgument("cloud", "has more than 2^31 - 1 points");
}

}  // namespace segmentation::detail
}  // namespace cloudforge
