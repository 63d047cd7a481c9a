#pragma once
// The global shift's constants (docs/FORMATS.md): coordinates too large for float are stored
// relative to PointCloud::origin, a point on a coarse grid.
#include <Eigen/Core>

namespace cloudforge {

// Beyond 1e5 m float32 spacing is 7.8 mm (1 cm from 131072 m): coordinates larger than this
// are stored relative to an origin.
inline constexpr double kGlobalShiftThreshold = 1e5;
// Origins are multiples of this many metres on every axis, so they print as whole numbers.
inline constexpr double kGlobalShiftGrid = 1000.0;

// `p` rounded to the nearest multiple of kGlobalShiftGrid on every axis.
inline Eigen::Vector3d global_shift_grid(const Eigen::Vector3d& p) {
  return (p / kGlobalShiftGrid).array().round() * kGlobalShiftGrid;
}

}  // namespace cloudforge
