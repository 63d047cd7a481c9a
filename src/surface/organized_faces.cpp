// Face candidates of one quad row and the two limits: an edge longer than a + b d + c d^2, or an
// edge whose direction lies within the shadow angle of the viewing ray (at a depth step the
// sensor sees the gap between foreground and background edge-on: such faces span no surface).
#include "surface/organized_faces.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "cloudforge/core/parallel.hpp"

namespace cloudforge::surface::detail {

FaceTests::FaceTests(const PointCloud& cloud, const OrganizedMeshOptions& options)
    : points_(cloud.points.data()),
      width_(cloud.width),
      step_(options.pixel_step),
      quad_columns_(cloud.width > options.pixel_step ? (cloud.width - 1) / options.pixel_step : 0),
      triangulation_(options.triangulation),
      origin_(cloud.sensor_pose.translation()),
      length_limit_(options.max_edge_length + options.max_edge_length_per_depth +
                        options.max_edge_length_per_depth2 >
                    0),
      angle_limit_(options.shadow_angle_deg > 0),
      store_shadowed_(options.store_shadowed),
      a_(static_cast<float>(options.max_edge_length)),
      b_(static_cast<float>(options.max_edge_length_per_depth)),
      c_(static_cast<float>(options.max_edge_length_per_depth2)),
      cos2_(static_cast<float>(
          std::pow(std::cos(options.shadow_angle_deg * std::numbers::pi / 180), 2))) {
  const Eigen::Vector3f axis = cloud.sensor_pose.linear().col(2);
  depth_.resize(cloud.size());
  parallel_for(cloud.size(), 1 << 14, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      const Eigen::Vector3f& p = points_[i];
      depth_[i] = p.allFinite() ? (p - origin_).dot(axis) : std::numeric_limits<float>::quiet_NaN();
    }
  });
}

unsigned FaceTests::edge_flags(std::size_t a, std::size_t b) const {
  const Eigen::Vector3f e = points_[b] - points_[a];
  const float e2 = e.squaredNorm();
  unsigned flags = 0;
  if (length_limit_) {
    const float d = std::max(depth_[a], depth_[b]);
    const float limit = a_ + d * (b_ + c_ * d);
    if (limit < 0 || e2 > limit * limit) flags |= kTooLong;
  }
  if (angle_limit_) {
    // |cos(ray, e)| >= cos(angle) without a square root; a zero-length edge counts as grazing.
    const Eigen::Vector3f ray = origin_ - points_[a];
    const float dot = ray.dot(e);
    if (dot * dot >= cos2_ * ray.squaredNorm() * e2) flags |= kGrazing;
  }
  return flags;
}

void FaceTests::offer(std::size_t a, std::size_t b, std::size_t c, FaceRow& out) const {
  const unsigned flags = edge_flags(a, b) | edge_flags(b, c) | edge_flags(c, a);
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
void FaceTests::offer_quad(std::size_t i, std::size_t r, std::size_t d, std::size_t dr,
                           FaceRow& out) const {
  const unsigned flags =
      edge_flags(i, r) | edge_flags(r, dr) | edge_flags(dr, d) | edge_flags(d, i);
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
        if (all) offer_quad(i, r, d, dr, out);
        break;
      case OrganizedTriangulation::AdaptiveCut:
        if (all) {
          // The right cut joins i-dr: taken unless that diagonal spans the larger depth change.
          if (std::abs(depth_[d] - depth_[r]) >= std::abs(depth_[i] - depth_[dr])) {
            offer(i, dr, r, out);
            offer(i, d, dr, out);
          } else {
            offer(i, d, r, out);
            offer(r, d, dr, out);
          }
          break;
        }
        // Three valid corners: the one face of the four candidates without the invalid one.
        if (vi && vdr && vr) offer(i, dr, r, out);
        if (vi && vd && vdr) offer(i, d, dr, out);
        if (vi && vd && vr) offer(i, d, r, out);
        if (vr && vd && vdr) offer(r, d, dr, out);
        break;
      case OrganizedTriangulation::RightCut:
        if (vi && vdr && vr) offer(i, dr, r, out);
        if (vi && vd && vdr) offer(i, d, dr, out);
        break;
      case OrganizedTriangulation::LeftCut:
        if (vi && vd && vr) offer(i, d, r, out);
        if (vr && vd && vdr) offer(r, d, dr, out);
        break;
    }
  }
}

}  // namespace cloudforge::surface::detail
