#pragma once
// Concatenation of clouds into one.
#include <span>

#include "cloudforge/core/point_cloud.hpp"

namespace cloudforge {

// All points of `clouds` in order, unorganized. An optional array (normals, colours, intensity) or
// extra field is kept only when every input has it (extra fields also need the same type and
// count). The sensor pose and the origin are the first cloud's; points of a cloud with another
// origin are re-expressed relative to it (offset added in double). O(total points).
PointCloud concatenate(std::span<const PointCloud* const> clouds);

}  // namespace cloudforge
