#pragma once
// Private to features/: the Darboux-frame pair features of PFH / FPFH, as PCL defines them.
#include <cmath>
#include <numbers>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace cloudforge::features::detail {

struct PairFeatures {
  float f1, f2, f3, f4;  // angle of n2 in (u, w) in [-pi, pi]; v . n2; u . d / |d|; |d|
};

// The source point is whichever of the two has the smaller angle between its normal and the
// line joining them (so (p1, p2) and (p2, p1) agree); u = n_source, v = d x u / |d x u|,
// w = u x v. Coincident points or a normal along the line give all zeros (PCL bins those too).
inline PairFeatures pair_features(const Eigen::Vector3f& p1, const Eigen::Vector3f& n1,
                                  const Eigen::Vector3f& p2, const Eigen::Vector3f& n2) {
  Eigen::Vector3f d = p2 - p1;
  PairFeatures f{0, 0, 0, d.norm()};
  if (f.f4 == 0.0f) {
    f.f4 = 0;
    return f;
  }
  Eigen::Vector3f u = n1, target = n2;
  const float angle1 = n1.dot(d) / f.f4;
  const float angle2 = n2.dot(d) / f.f4;
  // PCL compares acos(|angle1|) > acos(|angle2|); acos decreases, so this is the same test
  // without two transcendental calls per pair.
  if (std::fabs(angle1) < std::fabs(angle2)) {
    u = n2;
    target = n1;
    d = -d;
    f.f3 = -angle2;
  } else {
    f.f3 = angle1;
  }
  Eigen::Vector3f v = d.cross(u);
  const float v_norm = v.norm();
  if (v_norm == 0.0f) return PairFeatures{0, 0, 0, 0};
  v /= v_norm;
  const Eigen::Vector3f w = u.cross(v);
  f.f2 = v.dot(target);
  f.f1 = std::atan2(w.dot(target), u.dot(target));
  return f;
}

// Bin of an angle feature in [-pi, pi] / a cosine feature in [-1, 1], clamped (PCL's formulas,
// with its float 1 / (2 pi) constant, so values on a bin edge land where PCL puts them).
inline int angle_bin(float f, int bins) {
  constexpr float kInvTwoPi = 1.0f / (2.0f * std::numbers::pi_v<float>);
  const int b = static_cast<int>(std::floor(
      bins * ((static_cast<double>(f) + std::numbers::pi) * static_cast<double>(kInvTwoPi))));
  return b < 0 ? 0 : (b >= bins ? bins - 1 : b);
}
inline int cosine_bin(float f, int bins) {
  const int b = static_cast<int>(std::floor(bins * ((static_cast<double>(f) + 1.0) * 0.5)));
  return b < 0 ? 0 : (b >= bins ? bins - 1 : b);
}

}  // namespace cloudforge::features::detail
