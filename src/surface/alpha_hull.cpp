#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <utility>

#include "cloudforge/core/error.hpp"
#include "cloudforge/surface/hulls.hpp"
#include "surface/hull_geometry.hpp"
#include "surface/qhull_runner.hpp"

namespace cloudforge {
namespace {

using surface::detail::FinitePoints;
using surface::detail::Tri;
using surface::detail::triangle_circumradius;
using Vec = Eigen::Vector3d;
using Tet = std::array<std::uint32_t, 4>;
constexpr double kInfinity = std::numeric_limits<double>::infinity();

// The circumradius; a flat tetrahedron (cospherical points Qhull triangulated) takes its largest
// face's, the limit of the tetrahedra about to flatten onto that circle.
double tetrahedron_circumradius(const FinitePoints& p, const Tet& t) {
  const Vec &a = p.xyz[t[0]], &b = p.xyz[t[1]], &c = p.xyz[t[2]], &d = p.xyz[t[3]];
  const Vec u = b - a, v = c - a, w = d - a;
  const double det = u.dot(v.cross(w));
  const double edge =
      std::max({u.norm(), v.norm(), w.norm(), (c - b).norm(), (d - b).norm(), (d - c).norm()});
  if (std::abs(det) > 1e-12 * edge * edge * edge) {
    const Vec centre =
        u.squaredNorm() * v.cross(w) + v.squaredNorm() * w.cross(u) + w.squaredNorm() * u.cross(v);
    return centre.norm() / (2 * std::abs(det));
  }
  return std::max({triangle_circumradius(b, c, d), triangle_circumradius(a, c, d),
                   triangle_circumradius(a, b, d), triangle_circumradius(a, b, c)});
}

HullResult alpha_hull_3d(std::span<const Eigen::Vector3f> points, const AlphaHullOptions& o) {
  const auto finite = surface::detail::finite_points(points, 4, "a 3D alpha hull");
  const std::vector<std::uint32_t> simplices =
      surface::detail::qhull_delaunay(surface::detail::flat(finite), 3, "points");
  std::vector<Tet> tetrahedra;
  std::vector<char> kept;
  double volume = 0;
  for (std::size_t s = 0; s + 4 <= simplices.size(); s += 4) {
    const Tet& t = tetrahedra.emplace_back(
        Tet{simplices[s], simplices[s + 1], simplices[s + 2], simplices[s + 3]});
    kept.push_back(tetrahedron_circumradius(finite, t) <= o.alpha);
    if (!kept.back()) continue;
    const Vec& a = finite.xyz[t[0]];
    volume +=
        std::abs((finite.xyz[t[1]] - a).cross(finite.xyz[t[2]] - a).dot(finite.xyz[t[3]] - a)) / 6;
  }
  HullResult out = surface::detail::compact_hull(
      points, finite,
      surface::detail::boundary_faces(tetrahedra, kept, finite, o.include_sheets, o.alpha), {});
  out.volume = volume;
  out.delaunay_simplices = simplices.size() / 4;
  out.kept_simplices = static_cast<std::size_t>(std::count(kept.begin(), kept.end(), 1));
  return out;
}

HullResult alpha_hull_2d(std::span<const Eigen::Vector3f> points, const AlphaHullOptions& o) {
  const auto finite = surface::detail::finite_points(points, 3, "a 2D alpha hull");
  const auto frame = surface::detail::plane_frame(finite, o.plane_normal, "plane_normal");
  const std::vector<double> uv = surface::detail::project(finite, frame);
  const std::vector<std::uint32_t> simplices = surface::detail::qhull_delaunay(uv, 2, "points");
  std::vector<Tri> kept;
  double twice_area = 0;
  for (std::size_t s = 0; s + 3 <= simplices.size(); s += 3) {
    Tri t{simplices[s], simplices[s + 1], simplices[s + 2]};
    double twice = surface::detail::twice_area(uv, t[0], t[1], t[2]);
    if (twice < 0) {
      std::swap(t[1], t[2]);
      twice = -twice;
    }
    const auto at = [&](std::uint32_t i) { return Vec(uv[2 * i], uv[2 * i + 1], 0); };
    if (!(triangle_circumradius(at(t[0]), at(t[1]), at(t[2])) <= o.alpha)) continue;
    kept.push_back(t);
    twice_area += twice;
  }
  HullResult out = surface::detail::compact_hull(points, finite, kept,
                                                 surface::detail::boundary_loops(kept, uv));
  out.area = twice_area / 2;
  out.volume = 0;
  out.plane_normal = frame.normal;
  out.delaunay_simplices = simplices.size() / 3;
  out.kept_simplices = kept.size();
  return out;
}

}  // namespace

HullResult alpha_hull(std::span<const Eigen::Vector3f> points, const AlphaHullOptions& options) {
  if (!(options.alpha > 0)) {
    std::ostringstream got;
    got << options.alpha;
    throw InvalidArgument(
        "alpha", "must be > 0 metres (kAlphaInfinity for the convex hull), got " + got.str());
  }
  if (options.dimension == 3) return alpha_hull_3d(points, options);
  if (options.dimension == 2) return alpha_hull_2d(points, options);
  throw InvalidArgument("dimension", "must be 2 or 3, got " + std::to_string(options.dimension));
}

HullResult alpha_hull(const PointCloud& cloud, const AlphaHullOptions& options) {
  return alpha_hull(std::span<const Eigen::Vector3f>(cloud.points), options);
}

}  // namespace cloudforge
