#include "cloudforge/surface/greedy_projection.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>
#include <utility>

#include "cloudforge/core/error.hpp"
#include "cloudforge/search/kdtree.hpp"
#include "surface/greedy_projection_front.hpp"

namespace cloudforge {
namespace {

using surface::detail::GreedyState;

double radians(double degrees) {
  return degrees * std::numbers::pi / 180;
}

void validate(const GreedyProjectionOptions& o) {
  if (!(o.mu > 0 && o.mu <= 1000)) throw InvalidArgument("mu", "must be in (0, 1000]");
  if (!(o.search_radius >= 0 && std::isfinite(o.search_radius))) {
    throw InvalidArgument("search_radius", "must be finite and >= 0 metres (0 = automatic)");
  }
  if (o.maximum_nearest_neighbors < 3 || o.maximum_nearest_neighbors > 1000) {
    throw InvalidArgument("maximum_nearest_neighbors", "must be in [3, 1000]");
  }
  if (!(o.maximum_surface_angle_deg > 0 && o.maximum_surface_angle_deg <= 180)) {
    throw InvalidArgument("maximum_surface_angle_deg", "must be in (0, 180] degrees");
  }
  if (!(o.minimum_angle_deg >= 0 && o.minimum_angle_deg < 60)) {
    throw InvalidArgument("minimum_angle_deg", "must be in [0, 60) degrees");
  }
  if (!(o.maximum_angle_deg > 60 && o.maximum_angle_deg < 180)) {
    throw InvalidArgument("maximum_angle_deg", "must be in (60, 180) degrees");
  }
}

// Mean distance to the nearest other point, from up to 10000 evenly spread usable points.
double mean_spacing(const surface::detail::GreedyInput& in, const KdTree& tree,
                    const PointCloud& cloud) {
  const std::size_t step = std::max<std::size_t>(1, cloud.size() / 10000);
  std::vector<Neighbor> hood;
  double sum = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < cloud.size(); i += step) {
    if (in.state[i] == GreedyState::Unusable) continue;
    tree.knn(cloud.points[i], 8, hood);
    for (const Neighbor& nb : hood) {
      if (nb.squared_distance > 0) {
        sum += std::sqrt(static_cast<double>(nb.squared_distance));
        ++n;
        break;
      }
    }
  }
  return n ? sum / static_cast<double>(n) : 0;
}

surface::detail::GreedyInput prepare(const PointCloud& cloud) {
  surface::detail::GreedyInput in;
  const std::size_t n = cloud.size();
  in.points.resize(n);
  in.normals.resize(n);
  in.state.assign(n, GreedyState::Unusable);
  std::size_t usable = 0;
  for (std::size_t i = 0; i < n; ++i) {
    in.points[i] = cloud.points[i].cast<double>();
    in.normals[i] = cloud.normals[i].cast<double>();
    const double length = in.normals[i].norm();
    if (!is_finite(cloud.points[i]) || !is_finite(cloud.normals[i]) || !(length > 0)) continue;
    in.normals[i] /= length;
    in.state[i] = GreedyState::Free;
    ++usable;
  }
  if (usable < 3) {
    throw InvalidArgument("cloud", "has " + std::to_string(usable) +
                                       " points with finite coordinates and normals; greedy "
                                       "projection needs at least 3");
  }
  return in;
}

}  // namespace

GreedyProjectionResult greedy_projection(const PointCloud& cloud, const GreedyProjectionOptions& o,
                                         const Progress& progress) {
  validate(o);
  if (!cloud.has_normals()) {
    throw InvalidArgument("cloud",
                          "needs normals: run features.normals (cloudforge normals) first");
  }
  if (cloud.normals.size() != cloud.size()) {
    throw InvalidArgument("cloud", "has " + std::to_string(cloud.normals.size()) + " normals for " +
                                       std::to_string(cloud.size()) + " points");
  }
  if (cloud.size() >= surface::detail::kNoPoint) {
    throw InvalidArgument("cloud", "has more points than 32-bit vertex indices address");
  }
  surface::detail::GreedyInput in = prepare(cloud);
  const KdTree tree(cloud.points);
  GreedyProjectionResult out;
  out.search_radius = o.search_radius > 0 ? o.search_radius : 3 * mean_spacing(in, tree, cloud);
  if (!(out.search_radius > 0)) {
    throw InvalidArgument("cloud", "has all its points at one place; no automatic search_radius");
  }
  in.hoods = tree.search_all(
      cloud.points,
      Neighborhood::hybrid(o.maximum_nearest_neighbors, static_cast<float>(out.search_radius)));
  progress.check_cancelled();

  const surface::detail::GreedyLimits limits{
      .mu2 = o.mu * o.mu,
      .max_edge2 = out.search_radius * out.search_radius,
      .min_normal_cos = std::cos(radians(o.maximum_surface_angle_deg)),
      .signed_normals = o.normal_consistency,
      .min_angle = radians(o.minimum_angle_deg),
      .max_angle = radians(o.maximum_angle_deg)};
  surface::detail::GreedyFront front(in, limits);
  const auto n = static_cast<std::uint32_t>(cloud.size());
  std::size_t steps = 0;
  for (std::uint32_t s = 0; s < n; ++s) {
    if (!front.seed(s)) continue;
    ++out.patches;
    while (front.grow_once()) {
      if (++steps % 4096 == 0) {
        progress.check_cancelled();
        progress.update(static_cast<double>(s) / n, "greedy projection");
      }
    }
  }

  out.mesh.vertices = cloud.points;
  out.mesh.vertex_normals = cloud.normals;
  if (cloud.has_colors()) out.mesh.vertex_colors = cloud.colors;
  out.mesh.vertex_extra = cloud.extra;
  out.mesh.triangles = front.triangles();
  if (o.consistent_vertex_ordering) {
    for (Triangle& t : out.mesh.triangles) {
      const Eigen::Vector3d a = in.points[t[0]];
      const Eigen::Vector3d normal = in.normals[t[0]] + in.normals[t[1]] + in.normals[t[2]];
      if ((in.points[t[1]] - a).cross(in.points[t[2]] - a).dot(normal) < 0) {
        std::swap(t[1], t[2]);
      }
    }
  }
  for (std::uint32_t v = 0; v < n; ++v) {
    const GreedyState s = front.state(v);
    out.completed += s == GreedyState::Completed;
    out.boundary += s == GreedyState::Fringe || s == GreedyState::Boundary;
    out.free += s == GreedyState::Free;
  }
  out.boundary_edges = front.boundary_edges();
  progress.update(1, "greedy projection");
  return out;
}

}  // namespace cloudforge
