#pragma once
// The global shift of large coordinates (internal to io/; rule in docs/FORMATS.md): readers that
// see coordinates in double decide an origin, store points relative to it in float, and writers
// add it back.
#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Core>

#include "cloudforge/core/global_shift.hpp"

namespace cloudforge::io_detail {

constexpr double kShiftThreshold = kGlobalShiftThreshold;

// What the shift decision needs from the coordinates, gathered in file order.
struct ShiftScan {
  double max_abs = 0.0;  // largest magnitude of a finite point's coordinate
  bool has_first = false;
  Eigen::Vector3d first = Eigen::Vector3d::Zero();  // the first finite point

  void add(double x, double y, double z) {
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) return;
    max_abs = std::max({max_abs, std::fabs(x), std::fabs(y), std::fabs(z)});
    if (!has_first) has_first = true, first = {x, y, z};
  }
  // Combines with the scan of the points that follow these ones.
  void append(const ShiftScan& later) {
    max_abs = std::max(max_abs, later.max_abs);
    if (!has_first && later.has_first) has_first = true, first = later.first;
  }
  // Zero unless some coordinate exceeds kShiftThreshold.
  Eigen::Vector3d origin() const {
    if (!(max_abs > kShiftThreshold)) return Eigen::Vector3d::Zero();
    return global_shift_grid(first);  // the first finite point on the grid
  }
};

// float(value - origin), saturating to +-inf as the readers' float conversion does.
float shifted(double value, double origin);

// Appends origin + local (a true coordinate) in fixed notation with as many decimals as the
// shortest form of `local` has (at most 9), so 500000 + 0.123f prints as 500000.123.
void append_coordinate(std::string& out, double origin, float local);

}  // namespace cloudforge::io_detail
