// Face candidates of one quad row and the two limits: an edge longer than a + b d + c d^2, or an
// edge whose direction lies within the shadow angle of the viewing ray (at a depth step the
// sensor sees the gap between foreground and background edge-on: such faces span no surface).
#include "surface/organized_faces.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "cloudforge/core/parallel.hpp"

namespace cloudforge::surface::detail {

namespace {

// The frame depths are measured in. As the organized depth filters do (docs/DECISIONS.md,
// 2026-12-13): a sensor pose that puts most valid points behind the sensor while their raw z is
// in front (PCL's files with a VIEWPOINT half turn about x) is not the frame the points were
// measured in, and identity is used instead.
Eigen::Isometry3f measuring_frame(const PointCloud& cloud) {
  const Eigen::Isometry3f& pose = cloud.sensor_pose;
  if (pose.matrix() == Eigen::Matrix4f::Identity()) return pose;
  const Eigen::Vector3f origin = pose.translation(), axis = pose.linear().col(2);
  std::size_t seen = 0, in_front_posed = 0, in_front_raw = 0;
  const std::size_t step = std::max<std::size_t>(1, cloud.size() / 4096);
  for (std::size_t i = 0; i < cloud.size(); i += step) {
    const Eigen::Vector3f& p = cloud.points[i];
    if (!p.allFinite()) continue;
    ++seen;
    in_front_posed += (p - origin).dot(axis) > 0;
    in_front_raw += p.z() > 0;
  }
  if (2 * in_front_posed < seen && 2 * in_front_raw > seen) return Eigen::Isometry3f::Identity();
  return pose;
}

}  // namespace

FaceTests::FaceTests(const PointCloud& cloud, const OrganizedMeshOptions& options)
    : points_(cloud.points.data()),
      width_(cloud.width),
      step_(options.pixel_step),
      quad_columns_(cloud.width > options.pixel_step ? (cloud.width - 1) / options.pixel_step : 0),
      triangulation_(options.triangulation),
      length_limit_(options.max_edge_length + options.max_edge_length_per_depth +
                        options.max_edge_length_per_depth2 >
                    0),
      angle_limit_(options.shadow_angle_deg > 0),
      store_shadowed_(options.store_shadowed),
      a_(static_cast<float>(options.max_edge_length)),
      b_(static_cast<float>(options.max_edge_length_per_depth)),
      c_(static_cast<float>(options.max_edge_length_per_depth2)),
      // In float from the angle in float radians, as PCL's setAngleTolerance(deg2rad(angle)),
      // so that faces at the threshold fall the same way.
      cos_(std::abs(std::cos(static_cast<float>(options.shadow_angle_deg) * 0.017453293f))),
      cos2_(cos_ * cos_) {
  const Eigen::Isometry3f frame = measuring_frame(cloud);
  origin_ = frame.translation();
  const Eigen::Vector3f axis = frame.linear().col(2);
  depth_.resize(cloud.size());
  if (angle_limit_) ray2_.resize(cloud.size());
  parallel_for(cloud.size(), 1 << 14, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      const Eigen::Vector3f& p = points_[i];
      const bool ok = p.allFinite();
      depth_[i] = ok ? (p - origin_).dot(axis) : std::numeric_limits<float>::quiet_NaN();
      if (angle_limit_) ray2_[i] = ok ? cos2_ * (origin_ - p).squaredNorm() : 0.0f;
    }
  });
}

// Squared comparisons decide all but the faces within float rounding of a limit; those are
// decided as PCL's isShadowed does (lengths, cosines), so both keep the same faces.
template <bool kLength, bool kAngle>
inline unsigned FaceTests::edge_flags(std::size_t a, std::size_t b) const {
  constexpr float kLow = 1 - 1e-5f, kHigh = 1 + 1e-5f;
  const Eigen::Vector3f e = points_[b] - points_[a];
  const float e2 = e.squaredNorm();
  unsigned flags = 0;
  if constexpr (kLength) {
    const float d = std::max(depth_[a], depth_[b]);
    const float limit = a_ + b_ * d + c_ * d * d;  // PCL's order of rounding
    const float limit2 = limit * limit;
    if (limit < 0 || e2 > limit2 * kHigh || (e2 >= limit2 * kLow && std::sqrt(e2) > limit)) {
      flags |= kTooLong;
    }
  }
  if constexpr (kAngle) {
    // |cos(ray, e)| >= cos(angle); a zero-length edge counts as grazing.
    const Eigen::Vector3f ray = origin_ - points_[a];
    const float dot = ray.dot(e);
    const float lhs = dot * dot, rhs = ray2_[a] * e2;
    if (lhs > rhs * kHigh) {
      flags |= kGrazing;
    } else if (lhs >= rhs * kLow) {
      const float cosine = dot / (std::sqrt(ray.squaredNorm()) * std::sqrt(e2));
      if (std::isnan(cosine) || std::abs(cosine) >= cos_) flags |= kGrazing;
    }
  }
  return flags;
}

template <bool kLength, bool kAngle>
inline void FaceTests::offer(std::size_t a, std::size_t b, std::size_t c, FaceRow& out) const {
  const unsigned flags = edge_flags<kLength, kAngle>(a, b) | edge_flags<kLength, kAngle>(b, c) |
                         edge_flags<kLength, kAngle>(c, a);
  const Triangle face{static_cast<std::uint32_t>(a), static_cast<std::uint32_t>(b),
                      static_cast<std::uint32_t>(c)};
  if (flags == 0) {
    out.faces.push_back(face);
    return;
  }
  out.too_long += (flags & kTooLong) != 0;
  out.at_grazing_angle += (flags & kGrazing) != 0;
  if (store_shadowed_) out.shadowed.push_back(face);
}

// PCL's quad: all four sides tested (not the diagonal), then stored as its right-cut pair.
template <bool kLength, bool kAngle>
inline void FaceTests::offer_quad(std::size_t i, std::size_t r, std::size_t d, std::size_t dr,
                                  FaceRow& out) const {
  const unsigned flags = edge_flags<kLength, kAngle>(i, r) | edge_flags<kLength, kAngle>(r, dr) |
                         edge_flags<kLength, kAngle>(dr, d) | edge_flags<kLength, kAngle>(d, i);
  const auto u = [](std::size_t v) { return static_cast<std::uint32_t>(v); };
  if (flags == 0) {
    out.faces.push_back({u(i), u(dr), u(r)});
    out.faces.push_back({u(i), u(d), u(dr)});
    return;
  }
  out.too_long += (flags & kTooLong) != 0 ? 2 : 0;
  out.at_grazing_angle += (flags & kGrazing) != 0 ? 2 : 0;
  if (store_shadowed_) {
    out.shadowed.push_back({u(i), u(dr), u(r)});
    out.shadowed.push_back({u(i), u(d), u(dr)});
  }
}

void FaceTests::triangulate_row(std::size_t y, FaceRow& out) const {
  // One loop per combination of limits, so the tests left out cost nothing per edge.
  if (length_limit_) {
    angle_limit_ ? row<true, true>(y, out) : row<true, false>(y, out);
  } else {
    angle_limit_ ? row<false, true>(y, out) : row<false, false>(y, out);
  }
}

template <bool kLength, bool kAngle>
void FaceTests::row(std::size_t y, FaceRow& out) const {
  out.faces.reserve(2 * quad_columns_);
  const std::size_t down = step_ * width_;
  for (std::size_t q = 0; q < quad_columns_; ++q) {
    const std::size_t i = y * width_ + q * step_, r = i + step_, d = i + down, dr = d + step_;
    const bool vi = valid(i), vr = valid(r), vd = valid(d), vdr = valid(dr);
    if (int{vi} + int{vr} + int{vd} + int{vdr} < 3) continue;
    ++out.quads;
    const bool all = vi && vr && vd && vdr;
    switch (triangulation_) {
      case OrganizedTriangulation::Quads:
        if (all) offer_quad<kLength, kAngle>(i, r, d, dr, out);
        break;
      case OrganizedTriangulation::AdaptiveCut:
        if (all) {
          // The right cut joins i-dr: taken unless that diagonal spans the larger depth change.
          if (std::abs(depth_[d] - depth_[r]) >= std::abs(depth_[i] - depth_[dr])) {
            offer<kLength, kAngle>(i, dr, r, out);
            offer<kLength, kAngle>(i, d, dr, out);
          } else {
            offer<kLength, kAngle>(i, d, r, out);
            offer<kLength, kAngle>(r, d, dr, out);
          }
          break;
        }
        // Three valid corners: the one face of the four candidates without the invalid one.
        if (vi && vdr && vr) offer<kLength, kAngle>(i, dr, r, out);
        if (vi && vd && vdr) offer<kLength, kAngle>(i, d, dr, out);
        if (vi && vd && vr) offer<kLength, kAngle>(i, d, r, out);
        if (vr && vd && vdr) offer<kLength, kAngle>(r, d, dr, out);
        break;
      case OrganizedTriangulation::RightCut:
        if (vi && vdr && vr) offer<kLength, kAngle>(i, dr, r, out);
        if (vi && vd && vdr) offer<kLength, kAngle>(i, d, dr, out);
        break;
      case OrganizedTriangulation::LeftCut:
        if (vi && vd && vr) offer<kLength, kAngle>(i, d, r, out);
        if (vr && vd && vdr) offer<kLength, kAngle>(r, d, dr, out);
        break;
    }
  }
}

}  // namespace cloudforge::surface::detail
