#include "cloudforge/filters/pass_through.hpp"

#include <cmath>
#include <functional>

#include "cloudforge/core/error.hpp"
#include "geometric_selection.hpp"

namespace cloudforge {
namespace {

std::string field_list(const PointCloud& cloud) {
  std::string s = "x, y, z";
  if (cloud.has_normals()) s += ", normal_x, normal_y, normal_z";
  if (cloud.has_intensity()) s += ", intensity";
  if (cloud.has_colors()) s += ", r, g, b";
  for (const auto& e : cloud.extra) s += ", " + e.name;
  return s;
}

// The field's value of point i, as a double.
std::function<double(std::size_t)> field_reader(const PointCloud& cloud,
                                                const PassThroughOptions& o) {
  const std::string& f = o.field;
  auto need = [&](bool present, const char* what) {
    if (!present) {
      throw InvalidArgument("field", "'" + f + "': the cloud has no " + what +
                                         " (fields: " + field_list(cloud) + ")");
    }
  };
  auto scalar = [&] {
    if (o.component != 0) {
      throw InvalidArgument("component", "field '" + f +
                                             "' has one value per point; got component " +
                                             std::to_string(o.component));
    }
  };
  for (int a = 0; a < 3; ++a) {
    if (f == std::string(1, "xyz"[a])) {
      scalar();
      // True coordinates: limits are in the file's frame (global shift, docs/FORMATS.md).
      return [&cloud, a](std::size_t i) {
        return cloud.origin[a] + static_cast<double>(cloud.points[i][a]);
      };
    }
    if (f == std::string("normal_") + "xyz"[a]) {
      need(cloud.has_normals(), "normals");
      scalar();
      return [&cloud, a](std::size_t i) { return static_cast<double>(cloud.normals[i][a]); };
    }
  }
  if (f == "intensity") {
    need(cloud.has_intensity(), "intensity");
    scalar();
    return [&cloud](std::size_t i) { return static_cast<double>(cloud.intensity[i]); };
  }
  if (f == "r" || f == "g" || f == "b") {
    need(cloud.has_colors(), "colours");
    scalar();
    const char c = f[0];
    return [&cloud, c](std::size_t i) {
      const Rgb8& rgb = cloud.colors[i];
      return static_cast<double>(c == 'r' ? rgb.r : c == 'g' ? rgb.g : rgb.b);
    };
  }
  const Attribute* attr = cloud.extra.find(f);
  if (attr == nullptr) {
    throw InvalidArgument("field",
                          "no field '" + f + "' in the cloud (fields: " + field_list(cloud) + ")");
  }
  if (o.component >= attr->count) {
    throw InvalidArgument("component", "field '" + f + "' has " + std::to_string(attr->count) +
                                           " values per point; got component " +
                                           std::to_string(o.component));
  }
  const std::size_t c = o.component;
  return [attr, c](std::size_t i) { return attr->get(i, c); };
}

}  // namespace

std::vector<std::size_t> pass_through_indices(const PointCloud& cloud,
                                              const PassThroughOptions& options) {
  if (std::isnan(options.min)) throw InvalidArgument("min", "must not be NaN");
  if (std::isnan(options.max)) throw InvalidArgument("max", "must not be NaN");
  if (options.min > options.max) {
    throw InvalidArgument("min", "must be <= max (" + std::to_string(options.min) + " > " +
                                     std::to_string(options.max) + ")");
  }
  cloud.validate();
  const auto value = field_reader(cloud, options);
  const double lo = options.min, hi = options.max;
  const bool negative = options.negative;
  return filters::detail::indices_where(cloud.size(), [&](std::size_t i) {
    if (!cloud.points[i].allFinite()) return false;
    const double v = value(i);
    if (std::isnan(v)) return false;
    const bool inside = v >= lo && v <= hi;
    return inside != negative;
  });
}

PointCloud pass_through(const PointCloud& cloud, const PassThroughOptions& options) {
  return filters::detail::keep_points(cloud, pass_through_indices(cloud, options),
                                      options.keep_organized);
}

}  // namespace cloudforge
