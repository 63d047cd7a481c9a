#include "cloudforge/mesh/clean.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "cloudforge/core/error.hpp"
#include "cloudforge/search/voxel_hash.hpp"
#include "mesh/mesh_common.hpp"

namespace cloudforge {
namespace {

// representative[v]: the vertex v merges into (itself when it is kept); non-finite vertices stay
// alone.
std::vector<std::uint32_t> merge_targets(const TriangleMesh& mesh, double distance) {
  const std::size_t n = mesh.vertices.size();
  std::vector<std::uint32_t> rep(n);
  std::iota(rep.begin(), rep.end(), 0u);
  // Below the float spacing of the coordinates a distance only merges equal positions (and a
  // voxel grid that fine would have cell indices float cannot step through).
  float extent = 0;
  for (const auto& p : mesh.vertices) {
    if (p.allFinite()) extent = std::max(extent, p.cwiseAbs().maxCoeff());
  }
  if (distance <= 4 * std::numeric_limits<float>::epsilon() * extent) distance = 0;
  if (distance == 0) {
    std::vector<std::uint32_t> order;
    for (std::uint32_t v = 0; v < n; ++v) {
      if (mesh.vertices[v].allFinite()) order.push_back(v);
    }
    const auto less = [&](std::uint32_t a, std::uint32_t b) {
      const auto& p = mesh.vertices[a];
      const auto& q = mesh.vertices[b];
      if (p.x() != q.x()) return p.x() < q.x();
      if (p.y() != q.y()) return p.y() < q.y();
      if (p.z() != q.z()) return p.z() < q.z();
      return a < b;
    };
    std::sort(order.begin(), order.end(), less);
    for (std::size_t i = 1; i < order.size(); ++i) {
      if (mesh.vertices[order[i]] == mesh.vertices[order[i - 1]]) rep[order[i]] = rep[order[i - 1]];
    }
    return rep;
  }
  const float radius = static_cast<float>(distance);
  const VoxelHashGrid grid(mesh.vertices,
                           {.voxel_size = radius, .origin = Eigen::Vector3f::Zero()});
  std::vector<std::uint8_t> merged(n, 0);
  std::vector<Neighbor> near;
  for (std::uint32_t v = 0; v < n; ++v) {
    if (merged[v] || !mesh.vertices[v].allFinite()) continue;
    grid.radius_search(mesh.vertices[v], radius, near);
    for (const Neighbor& nb : near) {
      if (nb.index <= v || merged[nb.index]) continue;
      merged[nb.index] = 1;
      rep[nb.index] = v;
    }
  }
  return rep;
}

bool degenerate(const TriangleMesh& mesh, const Triangle& t) {
  if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) return true;
  const Eigen::Vector3d a = mesh.vertices[t[0]].cast<double>();
  const Eigen::Vector3d b = mesh.vertices[t[1]].cast<double>();
  const Eigen::Vector3d c = mesh.vertices[t[2]].cast<double>();
  if (!a.allFinite() || !b.allFinite() || !c.allFinite()) return true;
  return !(mesh::detail::area_normal(a, b, c).squaredNorm() > 0);
}

// Edges with more than two faces, and vertices whose faces form several edge-connected fans.
void report_non_manifold(CleanMeshResult& r) {
  const TriangleMesh& m = r.mesh;
  std::vector<std::uint64_t> edges;
  for (const Triangle& t : m.triangles) {
    for (int c = 0; c < 3; ++c) edges.push_back(mesh::detail::edge_key(t[c], t[(c + 1) % 3]));
  }
  std::sort(edges.begin(), edges.end());
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i;
    while (j < edges.size() && edges[j] == edges[i]) ++j;
    if (j - i > 2) {
      r.non_manifold_edges.push_back({static_cast<std::uint32_t>(edges[i] >> 32),
                                      static_cast<std::uint32_t>(edges[i] & 0xffffffffu)});
    }
    i = j;
  }
  const mesh::detail::VertexFaces around(m);
  std::vector<std::uint32_t> fan;
  for (std::uint32_t v = 0; v < m.vertices.size(); ++v) {
    const auto faces = around.of(v);
    fan.resize(faces.size());
    std::iota(fan.begin(), fan.end(), 0u);
    const auto root = [&](std::uint32_t x) {
      while (fan[x] != x) x = fan[x];
      return x;
    };
    // Faces around v that share a second vertex share an edge through v: join their fans.
    for (std::size_t i = 0; i < faces.size(); ++i) {
      for (std::size_t j = 0; j < i; ++j) {
        int shared = 0;
        for (std::uint32_t a : m.triangles[faces[i]]) {
          for (std::uint32_t b : m.triangles[faces[j]]) shared += a == b;
        }
        if (shared < 2) continue;
        const std::uint32_t x = root(static_cast<std::uint32_t>(i));
        const std::uint32_t y = root(static_cast<std::uint32_t>(j));
        fan[std::max(x, y)] = std::min(x, y);
      }
    }
    std::size_t fans = 0;
    for (std::size_t i = 0; i < faces.size(); ++i) fans += root(static_cast<std::uint32_t>(i)) == i;
    if (fans > 1) r.non_manifold_vertices.push_back(v);
  }
}

}  // namespace

CleanMeshResult clean_mesh(const TriangleMesh& mesh, const CleanMeshOptions& options) {
  if (!(options.merge_distance >= 0 && std::isfinite(options.merge_distance))) {
    throw InvalidArgument("merge_distance", "must be finite and >= 0");
  }
  mesh.validate();
  CleanMeshResult r;
  const std::vector<std::uint32_t> rep = merge_targets(mesh, options.merge_distance);
  for (std::uint32_t v = 0; v < rep.size(); ++v) r.merged_vertices += rep[v] != v;
  std::vector<Triangle> faces;
  std::vector<std::uint32_t> source;
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    const Triangle& t = mesh.triangles[f];
    const Triangle merged = {rep[t[0]], rep[t[1]], rep[t[2]]};
    if (options.remove_degenerate_faces && degenerate(mesh, merged)) {
      ++r.degenerate_faces;
      continue;
    }
    faces.push_back(merged);
    source.push_back(static_cast<std::uint32_t>(f));
  }
  if (options.remove_duplicate_faces) {
    std::vector<std::pair<Triangle, std::uint32_t>> sorted;  // corner set, position in faces
    for (std::uint32_t i = 0; i < faces.size(); ++i) {
      Triangle key = faces[i];
      std::sort(key.begin(), key.end());
      sorted.emplace_back(key, i);
    }
    std::sort(sorted.begin(), sorted.end());
    std::vector<std::uint8_t> drop(faces.size(), 0);
    for (std::size_t i = 1; i < sorted.size(); ++i) {
      if (sorted[i].first == sorted[i - 1].first) drop[sorted[i].second] = 1;
    }
    std::size_t k = 0;
    for (std::size_t i = 0; i < faces.size(); ++i) {
      if (drop[i]) continue;
      faces[k] = faces[i];
      source[k++] = source[i];
    }
    r.duplicate_faces = faces.size() - k;
    faces.resize(k);
    source.resize(k);
  }
  r.mesh = mesh::detail::keep_faces(mesh, faces, source);
  r.unreferenced_vertices = mesh.vertices.size() - r.merged_vertices - r.mesh.vertices.size();
  report_non_manifold(r);
  return r;
}

}  // namespace cloudforge
