// Input measurements for the surface methods (surface/cloud_checks.hpp).
#include "surface/cloud_checks.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace cloudforge::surface::detail {

using Vec = Eigen::Vector3d;

// Centre of the radius-r ball through a, b, c on the side of the unit normal n, if the
// triangle's circumcircle is small enough for it.
std::optional<Vec> ball_center(const Vec& a, const Vec& b, const Vec& c, const Vec& n, double r) {
  const Vec ab = b - a, ac = c - a, axb = ab.cross(ac);
  const double d = 2 * axb.squaredNorm();
  if (!(d > 1e-30)) return std::nullopt;
  const Vec o = a + (ac.squaredNorm() * axb.cross(ab) + ab.squaredNorm() * ac.cross(axb)) / d;
  const double rho2 = (o - a).squaredNorm();
  if (rho2 > r * r) return std::nullopt;
  return o + std::sqrt(r * r - rho2) * n;
}

double mean_spacing(const PointCloud& c, const KdTree& tree) {
  const std::size_t step = std::max<std::size_t>(1, c.size() / 10000);
  std::vector<Neighbor> hood;
  double sum = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < c.size(); i += step) {
    if (!is_finite(c.points[i])) continue;
    tree.knn(c.points[i], 2, hood);
    if (hood.size() < 2) continue;
    sum += std::sqrt(static_cast<double>(hood[1].squared_distance));
    ++n;
  }
  return n ? sum / static_cast<double>(n) : 0;
}

// The share of sampled neighbour pairs (a point and its 6 nearest, from up to 2000 points)
// whose normals point more than 90 degrees apart: near 0 on an oriented surface, ~0.5 when the
// signs are random, so the ball would roll on both sides at once.
double flipped_share(const PointCloud& c, const KdTree& tree) {
  const std::size_t step = std::max<std::size_t>(1, c.size() / 2000);
  std::vector<Neighbor> hood;
  std::size_t pairs = 0, flipped = 0;
  for (std::size_t i = 0; i < c.size(); i += step) {
    if (!is_finite(c.points[i]) || !is_finite(c.normals[i])) continue;
    tree.knn(c.points[i], 7, hood);
    for (const Neighbor& nb : hood) {
      if (nb.index == i || !is_finite(c.normals[nb.index])) continue;
      ++pairs;
      flipped += c.normals[i].dot(c.normals[nb.index]) < 0;
    }
  }
  return pairs ? static_cast<double>(flipped) / static_cast<double>(pairs) : 0;
}

// The bounding-box diagonal of the finite points, in double.
double finite_diagonal(const PointCloud& c) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::max()), hi = -lo;
  for (const auto& p : c.points) {
    if (!is_finite(p)) continue;
    lo = lo.cwiseMin(p.cast<double>());
    hi = hi.cwiseMax(p.cast<double>());
  }
  return (hi - lo).norm();
}

}  // namespace cloudforge::surface::detail
