#include "surface/hull_geometry.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

#include <Eigen/Eigenvalues>

#include "cloudforge/core/error.hpp"

namespace cloudforge::surface::detail {
namespace {

using Edge = std::pair<std::uint32_t, std::uint32_t>;

// Clockwise angle in (0, 2 pi] that turns direction r onto direction d.
double clockwise_angle(double rx, double ry, double dx, double dy) {
  double ccw = std::atan2(rx * dy - ry * dx, rx * dx + ry * dy);
  if (ccw < 0) ccw += 2 * std::numbers::pi;
  return 2 * std::numbers::pi - ccw;
}

}  // namespace

FinitePoints finite_points(std::span<const Eigen::Vector3f> points, std::size_t needed,
                           const std::string& what) {
  if (points.size() > static_cast<std::size_t>(INT_MAX)) {
    throw InvalidArgument("points", "holds more points than Qhull's 32-bit indices address");
  }
  FinitePoints out;
  out.input.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!is_finite(points[i])) {
      ++out.skipped;
      continue;
    }
    out.input.push_back(static_cast<std::uint32_t>(i));
    out.centre += points[i].cast<double>();
  }
  if (out.input.size() < needed) {
    throw InvalidArgument("points", "has " + std::to_string(out.input.size()) + " finite points; " +
                                        what + " needs at least " + std::to_string(needed));
  }
  out.centre /= static_cast<double>(out.input.size());
  out.xyz.reserve(out.input.size());
  for (const std::uint32_t i : out.input) out.xyz.push_back(points[i].cast<double>() - out.centre);
  return out;
}

std::span<const double> flat(const FinitePoints& points) {
  static_assert(sizeof(Eigen::Vector3d) == 3 * sizeof(double), "Vector3d is packed");
  return {points.xyz.empty() ? nullptr : points.xyz.front().data(), 3 * points.xyz.size()};
}

PlaneFrame plane_frame(const FinitePoints& points, const Eigen::Vector3d& normal,
                       const std::string& option) {
  PlaneFrame f;
  if (!normal.allFinite()) throw InvalidArgument(option, "must be finite");
  if (normal.squaredNorm() > 0) {
    f.normal = normal.normalized();
  } else {
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const auto& p : points.xyz) cov += p * p.transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(cov);
    f.normal = solver.eigenvectors().col(0);  // the smallest eigenvalue's
    Eigen::Index largest = 0;
    f.normal.cwiseAbs().maxCoeff(&largest);
    if (f.normal(largest) < 0) f.normal = -f.normal;
  }
  // u: the axis least along the normal, made perpendicular (+z gives u = x, v = y).
  Eigen::Index axis = 0;
  f.normal.cwiseAbs().minCoeff(&axis);
  const Eigen::Vector3d e = Eigen::Vector3d::Unit(axis);
  f.u = (e - e.dot(f.normal) * f.normal).normalized();
  f.v = f.normal.cross(f.u);
  return f;
}

std::vector<double> project(const FinitePoints& points, const PlaneFrame& frame) {
  std::vector<double> uv;
  uv.reserve(2 * points.xyz.size());
  for (const auto& p : points.xyz) {
    uv.push_back(p.dot(frame.u));
    uv.push_back(p.dot(frame.v));
  }
  return uv;
}

std::vector<std::vector<std::uint32_t>> boundary_loops(const std::vector<Tri>& triangles,
                                                       const std::vector<double>& uv) {
  std::vector<Edge> edges;
  edges.reserve(3 * triangles.size());
  for (const Tri& t : triangles) {
    for (int k = 0; k < 3; ++k) edges.emplace_back(t[k], t[(k + 1) % 3]);
  }
  std::sort(edges.begin(), edges.end());
  std::vector<Edge> border;  // sorted by origin
  for (const Edge& e : edges) {
    if (!std::binary_search(edges.begin(), edges.end(), Edge{e.second, e.first})) {
      border.push_back(e);
    }
  }
  std::vector<char> used(border.size(), 0);
  std::vector<std::vector<std::uint32_t>> loops;
  for (std::size_t start = 0; start < border.size(); ++start) {
    if (used[start]) continue;
    std::vector<std::uint32_t> loop;
    std::size_t at = start;
    used[at] = 1;
    while (true) {
      loop.push_back(border[at].first);
      const std::uint32_t a = border[at].first, b = border[at].second;
      const double rx = uv[2 * a] - uv[2 * b], ry = uv[2 * a + 1] - uv[2 * b + 1];
      const auto range =
          std::equal_range(border.begin(), border.end(), Edge{b, 0},
                           [](const Edge& x, const Edge& y) { return x.first < y.first; });
      std::size_t best = border.size();
      double best_angle = 0;
      for (auto it = range.first; it != range.second; ++it) {
        const auto i = static_cast<std::size_t>(it - border.begin());
        if (used[i] && i != start) continue;
        const std::uint32_t c = it->second;
        const double angle =
            clockwise_angle(rx, ry, uv[2 * c] - uv[2 * b], uv[2 * c + 1] - uv[2 * b + 1]);
        if (best == border.size() || angle < best_angle) {
          best = i;
          best_angle = angle;
        }
      }
      if (best == border.size() || best == start) break;
      used[best] = 1;
      at = best;
    }
    loops.push_back(std::move(loop));
  }
  return loops;
}

double triangle_circumradius(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                             const Eigen::Vector3d& c) {
  const double twice_area = (b - a).cross(c - a).norm();
  if (!(twice_area > 0)) return std::numeric_limits<double>::infinity();
  return (b - a).norm() * (c - b).norm() * (a - c).norm() / (2 * twice_area);
}

std::vector<Tri> boundary_faces(const std::vector<std::array<std::uint32_t, 4>>& tetrahedra,
                                const std::vector<char>& kept, const FinitePoints& points,
                                bool sheets, double sheet_alpha) {
  std::vector<Tri> faces;
  faces.reserve(4 * tetrahedra.size());
  for (std::array<std::uint32_t, 4> t : tetrahedra) {
    const Eigen::Vector3d& a = points.xyz[t[0]];
    if ((points.xyz[t[1]] - a).cross(points.xyz[t[2]] - a).dot(points.xyz[t[3]] - a) < 0) {
      std::swap(t[2], t[3]);
    }
    // Positively oriented (a, b, c, d): these windings face away from the fourth vertex.
    faces.push_back({t[1], t[2], t[3]});
    faces.push_back({t[0], t[1], t[3]});
    faces.push_back({t[0], t[3], t[2]});
    faces.push_back({t[0], t[2], t[1]});
  }
  std::vector<std::pair<Tri, std::uint32_t>> keyed;
  keyed.reserve(faces.size());
  for (std::size_t i = 0; i < faces.size(); ++i) {
    if (!sheets && !kept[i / 4]) continue;
    Tri key = faces[i];
    std::sort(key.begin(), key.end());
    keyed.emplace_back(key, static_cast<std::uint32_t>(i));
  }
  std::sort(keyed.begin(), keyed.end());
  std::vector<std::uint32_t> chosen;
  for (std::size_t i = 0; i < keyed.size();) {
    std::size_t j = i, kept_count = 0, kept_face = 0;
    for (; j < keyed.size() && keyed[j].first == keyed[i].first; ++j) {
      if (kept[keyed[j].second / 4]) {
        ++kept_count;
        kept_face = keyed[j].second;
      }
    }
    if (kept_count == 1) {
      chosen.push_back(static_cast<std::uint32_t>(kept_face));
    } else if (kept_count == 0 && sheets) {
      const Tri& f = keyed[i].first;
      if (triangle_circumradius(points.xyz[f[0]], points.xyz[f[1]], points.xyz[f[2]]) <=
          sheet_alpha) {
        chosen.push_back(keyed[i].second);  // the lowest index: the first tetrahedron's winding
      }
    }
    i = j;
  }
  std::sort(chosen.begin(), chosen.end());  // the tetrahedra's order, not the keys'
  std::vector<Tri> out;
  out.reserve(chosen.size());
  for (const std::uint32_t i : chosen) out.push_back(faces[i]);
  return out;
}

HullResult compact_hull(std::span<const Eigen::Vector3f> input, const FinitePoints& points,
                        const std::vector<Tri>& triangles,
                        const std::vector<std::vector<std::uint32_t>>& polygons) {
  constexpr std::uint32_t kUnused = UINT32_MAX;
  std::vector<std::uint32_t> remap(points.xyz.size(), kUnused);
  for (const Tri& t : triangles) {
    for (const std::uint32_t v : t) remap[v] = 0;
  }
  for (const auto& loop : polygons) {
    for (const std::uint32_t v : loop) remap[v] = 0;
  }
  HullResult out;
  out.skipped = points.skipped;
  for (std::size_t i = 0; i < remap.size(); ++i) {
    if (remap[i] == kUnused) continue;
    remap[i] = static_cast<std::uint32_t>(out.input_indices.size());
    out.input_indices.push_back(points.input[i]);
    out.mesh.vertices.push_back(input[points.input[i]]);
  }
  out.mesh.triangles.reserve(triangles.size());
  for (const Tri& t : triangles) {
    out.mesh.triangles.push_back({remap[t[0]], remap[t[1]], remap[t[2]]});
    const Eigen::Vector3d &a = points.xyz[t[0]], &b = points.xyz[t[1]], &c = points.xyz[t[2]];
    out.area += 0.5 * (b - a).cross(c - a).norm();
    out.volume += a.dot(b.cross(c)) / 6;
  }
  for (const auto& loop : polygons) {
    std::vector<std::uint32_t>& mapped = out.polygons.emplace_back();
    for (const std::uint32_t v : loop) mapped.push_back(remap[v]);
  }
  return out;
}

}  // namespace cloudforge::surface::detail
