#pragma once
// Private to surface/: what the hulls and the 2.5D Delaunay share: the finite points in double
// (centred, for Qhull and for measuring), projection frames, boundaries and compact results.
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cloudforge/surface/hulls.hpp"

namespace cloudforge::surface::detail {

using Tri = std::array<std::uint32_t, 3>;

struct FinitePoints {
  std::vector<std::uint32_t> input;  // input index of each finite point
  std::vector<Eigen::Vector3d> xyz;  // centred on `centre`, so far-off clouds keep their bits
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  std::size_t skipped = 0;  // non-finite points
};
// InvalidArgument("points") when there are fewer than `needed` finite points or too many for
// 32-bit indices.
FinitePoints finite_points(std::span<const Eigen::Vector3f> points, std::size_t needed,
                           const std::string& what);

// x, y, z of every point, flattened (Qhull's input): a view of `points.xyz`, no copy.
std::span<const double> flat(const FinitePoints& points);

// A right-handed frame (u, v, normal) of the projection plane.
struct PlaneFrame {
  Eigen::Vector3d u, v, normal;
};
// `normal` made unit (InvalidArgument(option) unless finite and non-zero), or, when it is zero,
// the points' least-squares plane normal with its largest component positive.
PlaneFrame plane_frame(const FinitePoints& points, const Eigen::Vector3d& normal,
                       const std::string& option);
// (u, v) of every point, flattened.
std::vector<double> project(const FinitePoints& points, const PlaneFrame& frame);

// The loops of directed edges that only one of `triangles` (counter-clockwise in `uv`) has, the
// region on their left; at a vertex two loops touch, each turns the tightest way, so loops stay
// simple.
std::vector<std::vector<std::uint32_t>> boundary_loops(const std::vector<Tri>& triangles,
                                                       const std::vector<double>& uv);

// The faces of the `kept` ones of `tetrahedra` that no other kept one has, wound away from it;
// with `sheets`, also the faces no kept tetrahedron has whose circumradius is <= sheet_alpha,
// wound as in the first tetrahedron that has them.
std::vector<Tri> boundary_faces(const std::vector<std::array<std::uint32_t, 4>>& tetrahedra,
                                const std::vector<char>& kept, const FinitePoints& points,
                                bool sheets, double sheet_alpha);

// The radius of the circle through a, b, c; infinity when they are collinear.
double triangle_circumradius(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                             const Eigen::Vector3d& c);

// A hull over the points `triangles` and `polygons` use (indices into `points`): renumbered to
// the used points in input order, with the mesh's area (3D) and its volume about the centre.
HullResult compact_hull(std::span<const Eigen::Vector3f> input, const FinitePoints& points,
                        const std::vector<Tri>& triangles,
                        const std::vector<std::vector<std::uint32_t>>& polygons);

// Twice the signed area of (a, b, c) in `uv`.
inline double twice_area(const std::vector<double>& uv, std::uint32_t a, std::uint32_t b,
                         std::uint32_t c) {
  const double ux = uv[2 * b] - uv[2 * a], uy = uv[2 * b + 1] - uv[2 * a + 1];
  const double vx = uv[2 * c] - uv[2 * a], vy = uv[2 * c + 1] - uv[2 * a + 1];
  return ux * vy - uy * vx;
}

}  // namespace cloudforge::surface::detail
