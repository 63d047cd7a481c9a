#include "cloudforge/mesh/components.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>

#include "cloudforge/core/error.hpp"
#include "cloudforge/mesh/mesh_normals.hpp"
#include "mesh/mesh_common.hpp"

namespace cloudforge {
namespace {

// Union-find whose roots are the smallest member, so labels never depend on the merge order.
std::uint32_t find(std::vector<std::uint32_t>& parent, std::uint32_t x) {
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];
    x = parent[x];
  }
  return x;
}

}  // namespace

MeshComponents connected_components(const TriangleMesh& mesh) {
  mesh.validate();
  const std::size_t faces = mesh.triangles.size();
  std::vector<std::pair<std::uint64_t, std::uint32_t>> edges;
  edges.reserve(3 * faces);
  for (std::size_t f = 0; f < faces; ++f) {
    const Triangle& t = mesh.triangles[f];
    for (int c = 0; c < 3; ++c) {
      const std::uint32_t u = t[c], v = t[(c + 1) % 3];
      if (u != v) edges.emplace_back(mesh::detail::edge_key(u, v), static_cast<std::uint32_t>(f));
    }
  }
  std::sort(edges.begin(), edges.end());
  std::vector<std::uint32_t> parent(faces);
  std::iota(parent.begin(), parent.end(), 0u);
  for (std::size_t i = 1; i < edges.size(); ++i) {
    if (edges[i].first != edges[i - 1].first) continue;
    const std::uint32_t x = find(parent, edges[i - 1].second), y = find(parent, edges[i].second);
    if (x != y) parent[std::max(x, y)] = std::min(x, y);
  }
  MeshComponents out;
  out.face_labels.resize(faces);
  const std::vector<double> areas = face_areas(mesh);
  constexpr std::uint32_t kNone = 0xffffffffu;
  std::vector<std::uint32_t> label_of_root(faces, kNone);
  for (std::size_t f = 0; f < faces; ++f) {
    const std::uint32_t root = find(parent, static_cast<std::uint32_t>(f));
    if (label_of_root[root] == kNone) {
      label_of_root[root] = static_cast<std::uint32_t>(out.face_counts.size());
      out.face_counts.push_back(0);
      out.areas.push_back(0);
    }
    const std::uint32_t label = label_of_root[root];
    out.face_labels[f] = label;
    ++out.face_counts[label];
    if (std::isfinite(areas[f])) out.areas[label] += areas[f];
  }
  return out;
}

RemoveComponentsResult remove_small_components(const TriangleMesh& mesh,
                                               const RemoveComponentsOptions& options) {
  if (!(options.min_area >= 0 && std::isfinite(options.min_area))) {
    throw InvalidArgument("min_area", "must be finite and >= 0");
  }
  if (!(options.min_area_fraction >= 0 && options.min_area_fraction <= 1)) {
    throw InvalidArgument("min_area_fraction", "must be in [0, 1]");
  }
  const MeshComponents parts = connected_components(mesh);
  const double largest =
      parts.areas.empty() ? 0 : *std::max_element(parts.areas.begin(), parts.areas.end());
  std::vector<std::uint8_t> keep(parts.count());
  RemoveComponentsResult result;
  for (std::size_t c = 0; c < parts.count(); ++c) {
    keep[c] = parts.face_counts[c] >= options.min_faces && parts.areas[c] >= options.min_area &&
              parts.areas[c] >= options.min_area_fraction * largest;
    if (keep[c]) {
      ++result.components_kept;
    } else {
      ++result.components_removed;
      result.faces_removed += parts.face_counts[c];
    }
  }
  std::vector<Triangle> faces;
  std::vector<std::uint32_t> source;
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    if (!keep[parts.face_labels[f]]) continue;
    faces.push_back(mesh.triangles[f]);
    source.push_back(static_cast<std::uint32_t>(f));
  }
  result.mesh = mesh::detail::keep_faces(mesh, faces, source);
  return result;
}

}  // namespace cloudforge
