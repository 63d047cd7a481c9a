#include "cloudforge/mesh/fill_holes.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <vector>

#include "cloudforge/core/error.hpp"
#include "mesh/mesh_common.hpp"

namespace cloudforge {
namespace {

using Vec = Eigen::Vector3d;

// The border edges as a map from each edge's start to its ends (usually one).
std::map<std::uint32_t, std::vector<std::uint32_t>> border_edges(const TriangleMesh& m) {
  std::vector<std::uint64_t> directed;
  directed.reserve(3 * m.triangles.size());
  for (const Triangle& t : m.triangles) {
    for (int e = 0; e < 3; ++e) {
      directed.push_back(std::uint64_t{t[e]} << 32 | t[(e + 1) % 3]);
    }
  }
  std::sort(directed.begin(), directed.end());
  std::map<std::uint32_t, std::vector<std::uint32_t>> out;
  for (const std::uint64_t d : directed) {
    const auto a = static_cast<std::uint32_t>(d >> 32), b = static_cast<std::uint32_t>(d);
    const std::uint64_t reverse = std::uint64_t{b} << 32 | a;
    if (!std::binary_search(directed.begin(), directed.end(), reverse)) out[a].push_back(b);
  }
  return out;
}

// The angle at `v` between its loop neighbours (radians): the sharpest ear is clipped first.
double ear_angle(const TriangleMesh& m, std::uint32_t prev, std::uint32_t v, std::uint32_t next) {
  const Vec p = m.vertices[v].cast<double>();
  const Vec a = m.vertices[prev].cast<double>() - p, b = m.vertices[next].cast<double>() - p;
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

// Closes the loop v0 -> v1 -> ... -> v0 (border edges of existing faces) with new faces, never
// adding an edge the mesh (or an earlier ear) already has; false when no ear is left that would
// not (the faces it added are then for the caller to drop).
bool clip_ears(const TriangleMesh& m, std::vector<std::uint32_t> loop,
               std::set<std::uint64_t>& edges, std::vector<Triangle>& out) {
  using mesh::detail::edge_key;
  while (loop.size() > 3) {
    std::size_t best = loop.size();
    double best_angle = INFINITY;
    for (std::size_t i = 0; i < loop.size(); ++i) {
      const std::size_t prev = (i + loop.size() - 1) % loop.size(), next = (i + 1) % loop.size();
      if (edges.contains(edge_key(loop[prev], loop[next]))) continue;
      const double angle = ear_angle(m, loop[prev], loop[i], loop[next]);
      if (angle < best_angle) best_angle = angle, best = i;
    }
    if (best == loop.size()) return false;
    const std::size_t prev = (best + loop.size() - 1) % loop.size();
    const std::size_t next = (best + 1) % loop.size();
    out.push_back({loop[next], loop[best], loop[prev]});  // uses the reversed border edges
    edges.insert(edge_key(loop[prev], loop[next]));
    loop.erase(loop.begin() + static_cast<std::ptrdiff_t>(best));
  }
  out.push_back({loop[2], loop[1], loop[0]});
  return true;
}

}  // namespace

FillHolesResult fill_small_holes(const TriangleMesh& mesh, const FillHolesOptions& o) {
  if (o.max_edges < 3) throw InvalidArgument("max_edges", "must be >= 3");
  mesh::detail::check_mesh(mesh, "mesh", false);
  FillHolesResult r;
  r.mesh = mesh;
  std::map<std::uint32_t, std::vector<std::uint32_t>> border = border_edges(mesh);
  std::vector<char> ambiguous(mesh.vertices.size(), 0);
  for (const auto& [a, ends] : border) ambiguous[a] = ends.size() > 1;
  std::set<std::uint64_t> edges;  // undirected, for the ears' new edges
  for (const Triangle& t : mesh.triangles) {
    for (int e = 0; e < 3; ++e) edges.insert(mesh::detail::edge_key(t[e], t[(e + 1) % 3]));
  }
  std::vector<Triangle> added;
  // Each loop from its lowest start vertex not yet walked: a fixed order.
  for (auto& [start, ends] : border) {
    if (ends.empty()) continue;
    std::vector<std::uint32_t> loop{start};
    bool open = ambiguous[start] != 0;
    std::uint32_t at = ends.back();
    ends.pop_back();
    while (at != start && loop.size() <= mesh.vertices.size()) {
      loop.push_back(at);
      auto it = border.find(at);
      if (it == border.end() || it->second.empty()) {
        open = true;  // a chain that does not come back: not a loop
        break;
      }
      open = open || ambiguous[at] != 0;
      const std::uint32_t next = it->second.back();
      it->second.pop_back();
      at = next;
    }
    if (open || at != start || loop.size() > o.max_edges) {
      ++r.left_open;
      continue;
    }
    const std::size_t before = added.size();
    if (!clip_ears(mesh, loop, edges, added)) {
      added.resize(before);  // no way to close it without a non-manifold edge
      ++r.left_open;
      continue;
    }
    r.faces_added += added.size() - before;
    ++r.filled;
  }
  r.mesh.triangles.insert(r.mesh.triangles.end(), added.begin(), added.end());
  if (!r.mesh.triangle_uvs.empty()) r.mesh.triangle_uvs.resize(3 * r.mesh.triangles.size());
  return r;
}

}  // namespace cloudforge
