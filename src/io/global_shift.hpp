#pragma once
// The global shift of large coordinates (internal to io/; rule in docs/FORMATS.md): readers that
// see coordinates in double decide an origin, store points relative to it in float, and writers
// add it back.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <Eigen/Core>

#include "cloudforge/core/global_shift.hpp"

namespace cloudforge::io::detail {

constexpr double kShiftThreshold = kGlobalShiftThreshold;

// What the shift decision needs from the coordinates, gathered in file order.
// Points with a coordinate beyond float's range (infinite as floats either way) are left out.
struct ShiftScan {
  double max_abs = 0.0;  // largest magnitude of a counted point's coordinate
  bool lossy = false;    // some counted coordinate is not exactly a float
  bool has_first = false;
  Eigen::Vector3d first = Eigen::Vector3d::Zero();  // the first counted point

  void add(double x, double y, double z) {
    constexpr double kFloatMax = std::numeric_limits<float>::max();
    const double m = std::max({std::fabs(x), std::fabs(y), std::fabs(z)});
    if (!(m <= kFloatMax)) return;  // NaN, infinite or beyond float
    max_abs = std::max(max_abs, m);
    for (const double c : {x, y, z}) {
      lossy = lossy || static_cast<double>(static_cast<float>(c)) != c;
    }
    if (!has_first) has_first = true, first = {x, y, z};
  }
  // Combines with the scan of the points that follow these ones.
  void append(const ShiftScan& later) {
    max_abs = std::max(max_abs, later.max_abs);
    lossy = lossy || later.lossy;
    if (!has_first && later.has_first) has_first = true, first = later.first;
  }
  // Zero unless some coordinate exceeds kShiftThreshold and float would change some coordinate
  // (integer or float-valued coordinates are exact as floats: no shift needed).
  Eigen::Vector3d origin() const {
    if (!(max_abs > kShiftThreshold) || !lossy) return Eigen::Vector3d::Zero();
    return global_shift_grid(first);  // the first finite point on the grid
  }
};

// float(value - origin), saturating to +-inf as the readers' float conversion does.
float shifted(double value, double origin);

// Appends origin + local (a true coordinate) in fixed notation with as many decimals as the
// shortest form of `local` has (at most 9), so 500000 + 0.123f prints as 500000.123.
void append_coordinate(std::string& out, double origin, float local);

}  // namespace cloudforge::io::detail
