#include "group_average.hpp"

#include <cmath>
#include <cstring>
#include <limits>

#include "cloudforge/core/parallel.hpp"

namespace cloudforge::filters::detail {
namespace {

constexpr std::size_t kGroupGrain = 512;
constexpr std::size_t kPrefetch = 16;  // members ahead: the gathers are random reads

template <typename T>
void prefetch(const T* p) {
  __builtin_prefetch(p, 0, 1);
}

// Calls body(g, members) for every group, in parallel over fixed runs of groups.
template <typename Body>
void for_groups(const PointGroups& groups, Body body) {
  parallel_for(groups.size(), kGroupGrain, [&](std::size_t b, std::size_t e) {
    for (std::size_t g = b; g < e; ++g) body(g, groups.of(g));
  });
}

// The mean of the group's points. `tail` runs from the group's first member to the end of all
// members, so the gather can prefetch across group boundaries (groups are often tiny).
Eigen::Vector3d centroid_of(std::span<const Eigen::Vector3f> points,
                            std::span<const std::uint32_t> tail, std::size_t n) {
  double x = 0, y = 0, z = 0;
  for (std::size_t j = 0; j < n; ++j) {
    if (j + kPrefetch < tail.size()) prefetch(&points[tail[j + kPrefetch]]);
    const Eigen::Vector3f& p = points[tail[j]];
    x += p.x();
    y += p.y();
    z += p.z();
  }
  const double inv = 1.0 / static_cast<double>(n);
  return {x * inv, y * inv, z * inv};
}

template <typename T>
T load(const std::byte* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

// Mean of each component over the group (floating: of the finite values, NaN when none;
// integer: rounded to nearest, half away from zero).
template <typename T>
void average_attribute(const Attribute& in, Attribute& out, const PointGroups& groups) {
  const std::size_t count = in.count;
  const std::byte* src = in.bytes.data();
  for_groups(groups, [&](std::size_t g, std::span<const std::uint32_t> members) {
    for (std::size_t c = 0; c < count; ++c) {
      double sum = 0;
      std::size_t used = 0;
      for (const std::uint32_t i : members) {
        const T v = load<T>(src + (i * count + c) * sizeof(T));
        if constexpr (std::is_floating_point_v<T>) {
          if (!std::isfinite(v)) continue;
        }
        sum += static_cast<double>(v);
        ++used;
      }
      double mean;
      if constexpr (std::is_floating_point_v<T>) {
        mean =
            used > 0 ? sum / static_cast<double>(used) : std::numeric_limits<double>::quiet_NaN();
      } else {
        mean = std::round(sum / static_cast<double>(used));
      }
      out.set(g, c, mean);
    }
  });
}

void average_extra(const Attribute& in, Attribute& out, const PointGroups& groups) {
  switch (in.type) {
    case ScalarType::Int8:
      return average_attribute<std::int8_t>(in, out, groups);
    case ScalarType::UInt8:
      return average_attribute<std::uint8_t>(in, out, groups);
    case ScalarType::Int16:
      return average_attribute<std::int16_t>(in, out, groups);
    case ScalarType::UInt16:
      return average_attribute<std::uint16_t>(in, out, groups);
    case ScalarType::Int32:
      return average_attribute<std::int32_t>(in, out, groups);
    case ScalarType::UInt32:
      return average_attribute<std::uint32_t>(in, out, groups);
    case ScalarType::Int64:
      return average_attribute<std::int64_t>(in, out, groups);
    case ScalarType::UInt64:
      return average_attribute<std::uint64_t>(in, out, groups);
    case ScalarType::Float32:
      return average_attribute<float>(in, out, groups);
    case ScalarType::Float64:
      return average_attribute<double>(in, out, groups);
  }
}

}  // namespace

PointGroups groups_from_rows(std::span<const std::uint32_t> members,
                             std::span<const std::uint32_t> offsets, std::size_t min_size,
                             std::vector<std::uint32_t>& storage) {
  const std::size_t rows = offsets.empty() ? 0 : offsets.size() - 1;
  if (min_size <= 1) {
    return {members, offsets.first(rows), offsets.subspan(offsets.empty() ? 0 : 1)};
  }
  std::size_t kept = 0;
  for (std::size_t g = 0; g < rows; ++g) kept += offsets[g + 1] - offsets[g] >= min_size ? 1 : 0;
  storage.resize(2 * kept);
  std::size_t k = 0;
  for (std::size_t g = 0; g < rows; ++g) {
    if (offsets[g + 1] - offsets[g] < min_size) continue;
    storage[k] = offsets[g];
    storage[kept + k] = offsets[g + 1];
    ++k;
  }
  const std::span<const std::uint32_t> all(storage);
  return {members, all.first(kept), all.subspan(kept)};
}

PointCloud average_groups(const PointCloud& cloud, const PointGroups& groups) {
  const std::size_t n = groups.size();
  PointCloud out;
  out.sensor_pose = cloud.sensor_pose;
  out.origin = cloud.origin;
  out.points.resize(n);
  if (cloud.has_normals()) out.normals.resize(n);
  if (cloud.has_colors()) out.colors.resize(n);
  if (cloud.has_intensity()) out.intensity.resize(n);
  constexpr float kNan = std::numeric_limits<float>::quiet_NaN();
  // The core arrays in one pass over each group's members (one gather of the member indices).
  for_groups(groups, [&](std::size_t g, std::span<const std::uint32_t> members) {
    out.points[g] = centroid_of(cloud.points, groups.tail(g), members.size()).cast<float>();
    if (cloud.has_colors() && members.size() + kPrefetch / 2 < groups.tail(g).size()) {
      prefetch(&cloud.colors[groups.tail(g)[members.size() + kPrefetch / 2]]);
    }
    if (cloud.has_normals()) {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      std::size_t used = 0;
      for (const std::uint32_t i : members) {
        const Eigen::Vector3f& v = cloud.normals[i];
        if (!v.allFinite()) continue;
        sum += v.cast<double>();
        ++used;
      }
      const double norm = sum.norm();
      out.normals[g] = used > 0 && norm > 1e-12 ? Eigen::Vector3f((sum / norm).cast<float>())
                                                : Eigen::Vector3f::Constant(kNan);
    }
    if (cloud.has_colors()) {
      std::uint64_t r = 0, gr = 0, b = 0;
      for (const std::uint32_t i : members) {
        r += cloud.colors[i].r;
        gr += cloud.colors[i].g;
        b += cloud.colors[i].b;
      }
      // Round half up: floor(sum / k + 1/2) in integers.
      const std::uint64_t k = members.size();
      auto mean = [k](std::uint64_t sum) {
        return static_cast<std::uint8_t>((2 * sum + k) / (2 * k));
      };
      out.colors[g] = {mean(r), mean(gr), mean(b)};
    }
    if (cloud.has_intensity()) {
      double sum = 0;
      std::size_t used = 0;
      for (const std::uint32_t i : members) {
        const float v = cloud.intensity[i];
        if (!std::isfinite(v)) continue;
        sum += v;
        ++used;
      }
      out.intensity[g] = used > 0 ? static_cast<float>(sum / static_cast<double>(used)) : kNan;
    }
  });
  for (const auto& entry : cloud.extra) {
    Attribute& dst = out.extra.add(entry.name, entry.attribute.type, entry.attribute.count, n);
    average_extra(entry.attribute, dst, groups);
  }
  out.set_unorganized();
  return out;
}

std::vector<std::size_t> nearest_to_centroids(const PointCloud& cloud, const PointGroups& groups) {
  std::vector<std::size_t> kept(groups.size());
  for_groups(groups, [&](std::size_t g, std::span<const std::uint32_t> members) {
    const Eigen::Vector3d c = centroid_of(cloud.points, groups.tail(g), members.size());
    double best = std::numeric_limits<double>::infinity();
    std::size_t pick = members[0];
    for (const std::uint32_t i : members) {
      const double d = (cloud.points[i].cast<double>() - c).squaredNorm();
      if (d < best) {
        best = d;
        pick = i;
      }
    }
    kept[g] = pick;
  });
  return kept;
}

std::vector<std::size_t> nearest_to_targets(const PointCloud& cloud, const PointGroups& groups,
                                            std::span<const Eigen::Vector3d> targets) {
  std::vector<std::size_t> kept(groups.size());
  for_groups(groups, [&](std::size_t g, std::span<const std::uint32_t> members) {
    double best = std::numeric_limits<double>::infinity();
    std::size_t pick = members[0];
    for (const std::uint32_t i : members) {
      const double d = (cloud.points[i].cast<double>() - targets[g]).squaredNorm();
      if (d < best) {
        best = d;
        pick = i;
      }
    }
    kept[g] = pick;
  });
  return kept;
}

}  // namespace cloudforge::filters::detail
