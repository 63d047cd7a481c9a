#pragma once
// Private to surface/: the only code that talks to Qhull (libqhull_r). Qhull's messages go to a
// memory stream, never to stdout or stderr, and its failures come back as InvalidArgument. The
// coordinates are handed to Qhull in place, not copied: none of the options used scales or
// joggles the caller's array (Delaunay lifts a copy).
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace cloudforge::surface::detail {

// A triangle of the 3D convex hull of `xyz` (x, y, z per point), counter-clockwise seen from
// outside, as indices into the points. Coplanar facets come triangulated (Qhull's Qt).
// InvalidArgument(option, ...) when the points span no volume (flat, collinear, coincident).
std::vector<std::array<std::uint32_t, 3>> qhull_convex_hull_3d(std::span<const double> xyz,
                                                               const std::string& option);

// The vertices of the 2D convex hull of `xy` (x, y per point), counter-clockwise.
// InvalidArgument(option, ...) when the points span no area.
std::vector<std::uint32_t> qhull_convex_hull_2d(std::span<const double> xy,
                                                const std::string& option);

// The Delaunay simplices (dim + 1 point indices each, flattened) of `coords` (dim = 2 or 3
// coordinates per point): Qhull's qdelaunay options (Qt Qbb Qc Qz), exact input, cospherical
// sets triangulated (some simplices may then be flat: the caller measures them on its own
// coordinates), coincident points left out. Deterministic.
std::vector<std::uint32_t> qhull_delaunay(std::span<const double> coords, int dim,
                                          const std::string& option);

}  // namespace cloudforge::surface::detail
