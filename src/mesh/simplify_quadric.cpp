#include "cloudforge/mesh/simplify_quadric.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

#include "cloudforge/core/error.hpp"
#include "mesh/mesh_common.hpp"
#include "mesh/quadric.hpp"

namespace cloudforge {
namespace {

using mesh::detail::area_normal;
using mesh::detail::Quadric;
using mesh::detail::triangle_quality;

enum class Placement : std::uint8_t { First, Second, Computed };

// One possible collapse of edge (a, b) into a, valid while neither vertex has changed since.
struct Candidate {
  double cost = 0;
  std::uint32_t a = 0, b = 0;  // a < b; a is kept
  std::uint32_t stamp_a = 0, stamp_b = 0;
  Eigen::Vector3d p;  // where a goes (normalised coordinates)
  Placement placement = Placement::First;
};

// Heap order: cheapest on top, ties by the vertex pair, so the result never depends on anything
// but the input.
bool later(const Candidate& x, const Candidate& y) {
  if (x.cost != y.cost) return x.cost > y.cost;
  if (x.a != y.a) return x.a > y.a;
  return x.b > y.b;
}

bool contains(const Triangle& t, std::uint32_t v) {
  return t[0] == v || t[1] == v || t[2] == v;
}

void check_options(const QuadricSimplifyOptions& o) {
  if (!(o.target_ratio > 0 && o.target_ratio <= 1)) {
    throw InvalidArgument("target_ratio", "must be in (0, 1]");
  }
  if (!(o.boundary_weight >= 0 && std::isfinite(o.boundary_weight))) {
    throw InvalidArgument("boundary_weight", "must be finite and >= 0");
  }
  if (!(o.max_normal_change_deg > 0 && o.max_normal_change_deg <= 180)) {
    throw InvalidArgument("max_normal_change_deg", "must be in (0, 180]");
  }
  if (!(o.min_triangle_quality >= 0 && o.min_triangle_quality < 1)) {
    throw InvalidArgument("min_triangle_quality", "must be in [0, 1)");
  }
}

class Decimator {
 public:
  Decimator(const TriangleMesh& mesh, const QuadricSimplifyOptions& options);
  void run(std::size_t target, QuadricSimplifyResult& result);
  TriangleMesh output() const;

 private:
  void build_quadrics();
  void find_edges();
  Candidate evaluate(std::uint32_t u, std::uint32_t v) const;
  bool acceptable(const Candidate& c);
  bool keeps_faces_sound(const Candidate& c, std::uint32_t moved, std::uint32_t other) const;
  void collapse(const Candidate& c);
  std::uint32_t next_tag() { return tag_ += 3; }

  const QuadricSimplifyOptions& options_;
  TriangleMesh attributes_;  // output positions (float) and attributes, blended per collapse
  Eigen::Vector3d center_;
  double scale_ = 1;
  std::vector<Eigen::Vector3d> pos_;  // (vertex - center) / scale: tolerances are scale-free
  std::vector<Quadric> quadric_;
  std::vector<Triangle> faces_;
  std::vector<std::uint8_t> face_alive_;
  std::vector<std::vector<std::uint32_t>> vertex_faces_;  // may list dead faces until compacted
  std::vector<std::uint32_t> stamp_;                      // bumped whenever a vertex changes
  std::vector<std::uint8_t> boundary_, locked_, dead_;
  std::vector<std::uint32_t> mark_;  // scratch flags per vertex, compared with tag_
  std::uint32_t tag_ = 0;
  std::vector<Candidate> heap_;
  std::size_t alive_faces_ = 0;
  double cos_max_change_ = 0;
};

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
  stamp_.assign(n, 0);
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
  heap_.reserve(edges.size() * 2);
  for (const auto& [v, u] : edges) {
    if (!locked_[u] && !locked_[v]) heap_.push_back(evaluate(v, u));
  }
  std::make_heap(heap_.begin(), heap_.end(), later);
}

// The best place for the merged vertex: an endpoint unless the midpoint or the quadric's
// minimiser is clearly cheaper (so corners stay exactly where they were).
Candidate Decimator::evaluate(std::uint32_t u, std::uint32_t v) const {
  Candidate c;
  c.a = std::min(u, v);
  c.b = std::max(u, v);
  c.stamp_a = stamp_[c.a];
  c.stamp_b = stamp_[c.b];
  const Quadric q = quadric_[c.a] + quadric_[c.b];
  const Eigen::Vector3d& pa = pos_[c.a];
  const Eigen::Vector3d& pb = pos_[c.b];
  const double length2 = (pb - pa).squaredNorm();
  const double tolerance = 1e-10 * q.weight() * length2;
  c.p = pa;
  c.cost = q.error(pa);
  const double cost_b = q.error(pb);
  if (cost_b < c.cost) {
    c.cost = cost_b;
    c.p = pb;
    c.placement = Placement::Second;
  }
  const Eigen::Vector3d mid = 0.5 * (pa + pb);
  Eigen::Vector3d best = mid;
  double best_cost = q.error(mid);
  Eigen::Vector3d x;
  if (q.minimizer(x) && (x - mid).squaredNorm() <= length2) {
    const double cost_x = q.error(x);
    if (cost_x < best_cost) {
      best = x;
      best_cost = cost_x;
    }
  }
  if (best_cost + tolerance < c.cost) {
    c.cost = best_cost;
    c.p = best;
    c.placement = Placement::Computed;
  }
  c.cost = std::max(c.cost, 0.0);
  return c;
}

// Faces around `moved` that survive the collapse keep their orientation and shape.
bool Decimator::keeps_faces_sound(const Candidate& c, std::uint32_t moved,
                                  std::uint32_t other) const {
  for (std::uint32_t f : vertex_faces_[moved]) {
    if (!face_alive_[f] || contains(faces_[f], other)) continue;
    const Triangle& t = faces_[f];
    const Eigen::Vector3d& p0 = pos_[t[0]];
    const Eigen::Vector3d& p1 = pos_[t[1]];
    const Eigen::Vector3d& p2 = pos_[t[2]];
    const Eigen::Vector3d& q0 = t[0] == moved ? c.p : p0;
    const Eigen::Vector3d& q1 = t[1] == moved ? c.p : p1;
    const Eigen::Vector3d& q2 = t[2] == moved ? c.p : p2;
    const Eigen::Vector3d before = area_normal(p0, p1, p2);
    const Eigen::Vector3d after = area_normal(q0, q1, q2);
    if (after.dot(before) < cos_max_change_ * before.norm() * after.norm()) return false;
    const double quality = triangle_quality(q0, q1, q2);
    if (quality < options_.min_triangle_quality && quality < triangle_quality(p0, p1, p2)) {
      return false;
    }
  }
  return true;
}

bool Decimator::acceptable(const Candidate& c) {
  const std::uint32_t a = c.a, b = c.b;
  std::size_t shared = 0;
  for (std::uint32_t f : vertex_faces_[a]) shared += face_alive_[f] && contains(faces_[f], b);
  if (shared == 0 || shared > 2) return false;
  if (shared == 2 && boundary_[a] && boundary_[b]) return false;  // would pinch two borders
  // Link condition: the vertices next to both a and b are exactly the faces' opposite corners.
  const std::uint32_t in_a = next_tag() - 2, in_both = in_a + 1, in_b = in_a + 2;
  std::size_t common = 0, around = 0;
  for (std::uint32_t f : vertex_faces_[a]) {
    if (!face_alive_[f]) continue;
    for (std::uint32_t w : faces_[f]) {
      if (w == a || w == b || mark_[w] == in_a) continue;
      mark_[w] = in_a;
      ++around;
    }
  }
  for (std::uint32_t f : vertex_faces_[b]) {
    if (!face_alive_[f]) continue;
    for (std::uint32_t w : faces_[f]) {
      if (w == a || w == b || mark_[w] == in_both || mark_[w] == in_b) continue;
      if (mark_[w] == in_a) {
        mark_[w] = in_both;
        ++common;
      } else {
        mark_[w] = in_b;
        ++around;
      }
    }
  }
  if (common != shared || around < 3) return false;  // < 3: a tetrahedron would fold flat
  return keeps_faces_sound(c, a, b) && keeps_faces_sound(c, b, a);
}

void Decimator::collapse(const Candidate& c) {
  const std::uint32_t a = c.a, b = c.b;
  const Eigen::Vector3d edge = pos_[b] - pos_[a];
  double t = c.placement == Placement::First ? 0 : 1;
  if (c.placement == Placement::Computed) {
    t = std::clamp((c.p - pos_[a]).dot(edge) / edge.squaredNorm(), 0.0, 1.0);
  }
  mesh::detail::blend_vertex_attributes(attributes_, a, b, t);
  if (c.placement == Placement::Second) {
    attributes_.vertices[a] = attributes_.vertices[b];
  } else if (c.placement == Placement::Computed) {
    attributes_.vertices[a] = (c.p * scale_ + center_).cast<float>();
  }
  pos_[a] = c.p;
  quadric_[a] += quadric_[b];
  boundary_[a] = boundary_[a] || boundary_[b];
  auto& faces_a = vertex_faces_[a];
  for (std::uint32_t f : vertex_faces_[b]) {
    if (!face_alive_[f]) continue;
    Triangle& tri = faces_[f];
    if (contains(tri, a)) {
      face_alive_[f] = 0;
      --alive_faces_;
    } else {
      for (std::uint32_t& w : tri) w = w == b ? a : w;
      faces_a.push_back(f);
    }
  }
  std::erase_if(faces_a, [&](std::uint32_t f) { return !face_alive_[f]; });
  vertex_faces_[b] = {};
  dead_[b] = 1;
  ++stamp_[a];
  ++stamp_[b];
  const std::uint32_t tag = next_tag();
  for (std::uint32_t f : faces_a) {
    for (std::uint32_t w : faces_[f]) {
      if (w == a || mark_[w] == tag) continue;
      mark_[w] = tag;
      if (locked_[w]) continue;
      heap_.push_back(evaluate(a, w));
      std::push_heap(heap_.begin(), heap_.end(), later);
    }
  }
}

void Decimator::run(std::size_t target, QuadricSimplifyResult& result) {
  while (alive_faces_ > target && !heap_.empty()) {
    std::pop_heap(heap_.begin(), heap_.end(), later);
    const Candidate c = heap_.back();
    heap_.pop_back();
    if (dead_[c.a] || dead_[c.b] || stamp_[c.a] != c.stamp_a || stamp_[c.b] != c.stamp_b) continue;
    if (!acceptable(c)) {
      ++result.rejected;
      continue;
    }
    collapse(c);
    ++result.collapses;
  }
  result.target_reached = alive_faces_ <= target;
}

TriangleMesh Decimator::output() const {
  std::vector<Triangle> kept;
  kept.reserve(alive_faces_);
  for (std::size_t f = 0; f < faces_.size(); ++f) {
    if (face_alive_[f]) kept.push_back(faces_[f]);
  }
  return mesh::detail::keep_faces(attributes_, kept);
}

}  // namespace

QuadricSimplifyResult simplify_quadric(const TriangleMesh& mesh,
                                       const QuadricSimplifyOptions& options) {
  check_options(options);
  mesh::detail::check_mesh(mesh, "mesh", true);
  const std::size_t faces = mesh.triangles.size();
  const std::size_t target =
      options.target_faces > 0
          ? options.target_faces
          : std::max<std::size_t>(
                1, static_cast<std::size_t>(std::llround(options.target_ratio * double(faces))));
  QuadricSimplifyResult result;
  Decimator decimator(mesh, options);
  decimator.run(target, result);
  result.mesh = decimator.output();
  return result;
}

}  // namespace cloudforge
