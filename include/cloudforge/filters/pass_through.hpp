#pragma once
// Pass-through: keep the points whose value of one field lies within [min, max] (or, negative,
// outside it). Any field: x, y, z, normal_x/y/z, intensity, r, g, b, or an extra field by name
// with a component index for multi-valued fields.
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "cloudforge/core/point_cloud.hpp"

namespace cloudforge {

struct PassThroughOptions {
  std::string field = "z";    // x y z normal_x normal_y normal_z intensity r g b, or an extra name
  std::size_t component = 0;  // value index within a multi-valued extra field (0 otherwise)
  // Limits in the field's units (metres for x y z), both inclusive; min <= max.
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool negative = false;        // keep the points outside [min, max] instead
  bool keep_organized = false;  // keep the input layout; points not kept get NaN coordinates
};

// Indices (ascending) of the points kept: finite coordinates and a field value that is not NaN and
// lies in [min, max] (outside it when negative). A point with NaN coordinates or a NaN value
// never passes, negative or not. O(n), in parallel. Throws InvalidArgument("field") for a field
// the cloud does not have, ("component") for a component out of range, ("min"/"max") for NaN
// limits or min > max, and for an inconsistent cloud.
std::vector<std::size_t> pass_through_indices(const PointCloud& cloud,
                                              const PassThroughOptions& options);

// The kept points with every attribute: unorganized, or with keep_organized the input's layout
// with every other point's coordinates set to NaN (its other attributes stay). Same throws.
PointCloud pass_through(const PointCloud& cloud, const PassThroughOptions& options);

}  // namespace cloudforge
