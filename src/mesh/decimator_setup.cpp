#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "mesh/decimator.hpp"
#include "mesh/mesh_common.hpp"

namespace cloudforge::mesh::detail {

Decimator::Decimator(const TriangleMesh& mesh, const QuadricSimplifyOptions& options)
    : options_(options) {
  const std::size_t n = mesh.vertices.size();
  attributes_.vertices = mesh.vertices;
  attributes_.vertex_normals = mesh.vertex_normals;
  attributes_.vertex_colors = mesh.vertex_colors;
  attributes_.vertex_extra = mesh.vertex_extra;
  Eigen::AlignedBox3d box;
  for (const auto& v : mesh.vertices) box.extend(v.cast<double>());
  center_ = box.center();
  const double diagonal = box.diagonal().norm();
  scale_ = diagonal > 0 ? diagonal : 1;
  pos_.resize(n);
  for (std::size_t v = 0; v < n; ++v)
    pos_[v] = (mesh.vertices[v].cast<double>() - center_) / scale_;
  faces_.reserve(mesh.triangles.size());
  for (const Triangle& t : mesh.triangles) {
    if (t[0] != t[1] && t[1] != t[2] && t[0] != t[2]) faces_.push_back(t);
  }
  face_alive_.assign(faces_.size(), 1);
  alive_faces_ = faces_.size();
  std::vector<std::uint32_t> degree(n, 0);
  for (const Triangle& t : faces_) {
    for (std::uint32_t v : t) ++degree[v];
  }
  vertex_faces_.resize(n);
  for (std::size_t v = 0; v < n; ++v) vertex_faces_[v].reserve(degree[v] + 4);
  for (std::size_t f = 0; f < faces_.size(); ++f) {
    for (std::uint32_t v : faces_[f]) vertex_faces_[v].push_back(static_cast<std::uint32_t>(f));
  }
  quadric_.resize(n);
  changed_.assign(n, 0);
  boundary_.assign(n, 0);
  locked_.assign(n, 0);
  dead_.assign(n, 0);
  mark_.assign(n, 0);
  cos_max_change_ = std::cos(options.max_normal_change_deg * 3.14159265358979323846 / 180);
  build_quadrics();
  find_edges();
}

// Each face's plane, weighted by its area, on its three corners.
void Decimator::build_quadrics() {
  for (const Triangle& t : faces_) {
    const Eigen::Vector3d n = area_normal(pos_[t[0]], pos_[t[1]], pos_[t[2]]);
    const double len = n.norm();
    if (!(len > 0)) continue;
    const Eigen::Vector3d unit = n / len;
    const Quadric q = Quadric::plane(unit, -unit.dot(pos_[t[0]]), len / 2);
    for (std::uint32_t v : t) quadric_[v] += q;
  }
}

// Every edge once: boundary edges (one face) get their perpendicular planes, vertices of edges
// with more than two faces are locked, the rest become the first candidates.
void Decimator::find_edges() {
  std::vector<std::uint32_t> count(pos_.size(), 0), around;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> edges;
  edges.reserve(faces_.size() * 3 / 2 + 16);
  for (std::uint32_t v = 0; v < pos_.size(); ++v) {
    const std::uint32_t tag = next_tag();
    around.clear();
    for (std::uint32_t f : vertex_faces_[v]) {
      for (std::uint32_t u : faces_[f]) {
        if (u == v) continue;
        if (mark_[u] != tag) {
          mark_[u] = tag;
          count[u] = 0;
          around.push_back(u);
        }
        ++count[u];
      }
    }
    for (std::uint32_t u : around) {
      if (u < v) continue;
      edges.emplace_back(v, u);
      if (count[u] > 2) locked_[u] = locked_[v] = 1;
      if (count[u] != 1) continue;
      boundary_[u] = boundary_[v] = 1;
      if (options_.boundary_weight == 0) continue;
      for (std::uint32_t f : vertex_faces_[v]) {
        if (!contains(faces_[f], u)) continue;
        const Triangle& t = faces_[f];
        const Eigen::Vector3d e = pos_[u] - pos_[v];
        const Eigen::Vector3d plane = e.cross(area_normal(pos_[t[0]], pos_[t[1]], pos_[t[2]]));
        const double len = plane.norm();
        if (!(len > 0)) break;
        const Eigen::Vector3d unit = plane / len;
        const Quadric q =
            Quadric::plane(unit, -unit.dot(pos_[v]), options_.boundary_weight * e.squaredNorm());
        quadric_[u] += q;
        quadric_[v] += q;
        break;
      }
    }
  }
  queue_.reserve(edges.size() * 3);
  for (const auto& [v, u] : edges) {
    if (!locked_[u] && !locked_[v]) queue_.append(queued(v, u));
  }
  queue_.heapify();
}

// Starts the queue afresh from the current edges when the push numbers would overflow.
void Decimator::requeue() {
  queue_.clear();
  pushes_ = 0;
  std::fill(changed_.begin(), changed_.end(), 0u);
  for (std::uint32_t v = 0; v < pos_.size(); ++v) {
    if (dead_[v] || locked_[v]) continue;
    const std::uint32_t tag = next_tag();
    for (std::uint32_t f : vertex_faces_[v]) {
      if (!face_alive_[f]) continue;
      for (std::uint32_t u : faces_[f]) {
        if (u <= v || locked_[u] || mark_[u] == tag) continue;
        mark_[u] = tag;
        queue_.append(queued(v, u));
      }
    }
  }
  queue_.heapify();
}

TriangleMesh Decimator::output() const {
  std::vector<Triangle> kept;
  kept.reserve(alive_faces_);
  for (std::size_t f = 0; f < faces_.size(); ++f) {
    if (face_alive_[f]) kept.push_back(faces_[f]);
  }
  return keep_faces(attributes_, kept);
}

}  // namespace cloudforge::mesh::detail
