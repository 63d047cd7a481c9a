#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "mesh/decimator.hpp"
#include "mesh/mesh_common.hpp"

namespace cloudforge::mesh::detail {

// The best place for the merged vertex: an endpoint unless the midpoint or the quadric's
// minimiser is clearly cheaper (so corners stay exactly where they were).
Candidate Decimator::evaluate(std::uint32_t u, std::uint32_t v) const {
  Candidate c;
  c.a = std::min(u, v);
  c.b = std::max(u, v);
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
  blend_vertex_attributes(attributes_, a, b, t);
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
  changed_[a] = changed_[b] = pushes_;
  const std::uint32_t tag = next_tag();
  for (std::uint32_t f : faces_a) {
    for (std::uint32_t w : faces_[f]) {
      if (w == a || mark_[w] == tag) continue;
      mark_[w] = tag;
      if (locked_[w]) continue;
      push(a, w);
    }
  }
}

void Decimator::run(std::size_t target, QuadricSimplifyResult& result) {
  while (alive_faces_ > target && !queue_.empty()) {
    const QueuedCollapse q = queue_.pop();
    if (dead_[q.a] || dead_[q.b] || q.pushed() < changed_[q.a] || q.pushed() < changed_[q.b]) {
      continue;
    }
    const Candidate c = evaluate(q.a, q.b);  // the same inputs as when queued: the same result
    if (!acceptable(c)) {
      ++result.rejected;
      continue;
    }
    collapse(c);
    ++result.collapses;
  }
  result.target_reached = alive_faces_ <= target;
}

}  // namespace cloudforge::mesh::detail
