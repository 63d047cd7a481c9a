#include "cloudforge/surface/delaunay_2d5.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "cloudforge/core/error.hpp"
#include "surface/hull_geometry.hpp"
#include "surface/qhull_runner.hpp"

namespace cloudforge {
namespace {

double squared_edge(const std::vector<double>& uv, std::uint32_t a, std::uint32_t b) {
  const double dx = uv[2 * a] - uv[2 * b], dy = uv[2 * a + 1] - uv[2 * b + 1];
  return dx * dx + dy * dy;
}

}  // namespace

Delaunay2d5Result delaunay_2d5(std::span<const Eigen::Vector3f> points,
                               const Delaunay2d5Options& options) {
  if (!(options.max_edge_length >= 0) || !std::isfinite(options.max_edge_length)) {
    throw InvalidArgument("max_edge_length", "must be finite and >= 0 metres (0 = no limit)");
  }
  const auto finite = surface::detail::finite_points(points, 3, "a 2.5D Delaunay triangulation");
  const auto frame = surface::detail::plane_frame(finite, options.up, "up");
  const std::vector<double> uv = surface::detail::project(finite, frame);
  const std::vector<std::uint32_t> simplices = surface::detail::qhull_delaunay(uv, 2, "points");
  // Heights below a few float roundings of a triangle's own coordinates are noise: the slivers a
  // Delaunay triangulation lays along a straight border that float storage made slightly wavy.
  // (Per triangle: one far outlier must not make every triangle look flat.)
  const auto min_height = [&](const std::array<std::uint32_t, 3>& t) {
    float largest = 0;
    for (const std::uint32_t v : t) {
      largest = std::max(largest, points[finite.input[v]].cwiseAbs().maxCoeff());
    }
    return 4 * static_cast<double>(std::numeric_limits<float>::epsilon()) * largest;
  };

  Delaunay2d5Result out;
  out.up = frame.normal;
  out.skipped = finite.skipped;
  out.mesh.vertices.assign(points.begin(), points.end());
  std::vector<char> used(finite.xyz.size(), 0);
  for (std::size_t s = 0; s + 3 <= simplices.size(); s += 3) {
    std::array<std::uint32_t, 3> t{simplices[s], simplices[s + 1], simplices[s + 2]};
    double twice = surface::detail::twice_area(uv, t[0], t[1], t[2]);
    if (twice < 0) {
      std::swap(t[1], t[2]);
      twice = -twice;
    }
    const double longest = std::max(
        {squared_edge(uv, t[0], t[1]), squared_edge(uv, t[1], t[2]), squared_edge(uv, t[2], t[0])});
    // twice / base = the height over the longest edge.
    if (!(twice > std::max(1e-12 * longest, min_height(t) * std::sqrt(longest)))) {
      ++out.degenerate_triangles;
      continue;
    }
    // Lengths, not squares: a tiny limit must not underflow to "no limit".
    if (options.max_edge_length > 0 && std::sqrt(longest) > options.max_edge_length) {
      ++out.long_triangles;
      continue;
    }
    for (const std::uint32_t v : t) used[v] = 1;
    out.mesh.triangles.push_back({finite.input[t[0]], finite.input[t[1]], finite.input[t[2]]});
  }
  out.unused = static_cast<std::size_t>(std::count(used.begin(), used.end(), 0));
  return out;
}

Delaunay2d5Result delaunay_2d5(const PointCloud& cloud, const Delaunay2d5Options& options) {
  Delaunay2d5Result out = delaunay_2d5(std::span<const Eigen::Vector3f>(cloud.points), options);
  if (cloud.has_normals()) out.mesh.vertex_normals = cloud.normals;
  if (cloud.has_colors()) out.mesh.vertex_colors = cloud.colors;
  out.mesh.vertex_extra = cloud.extra;
  return out;
}

}  // namespace cloudforge
