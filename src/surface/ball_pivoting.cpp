#include "cloudforge/surface/ball_pivoting.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <deque>
#include <limits>
#include <optional>
#include <string>
#include <utility>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/search/kdtree.hpp"
#include "surface/cloud_checks.hpp"

namespace cloudforge {
namespace {

using surface::detail::ball_center;
using surface::detail::finite_diagonal;
using surface::detail::flipped_share;
using surface::detail::mean_spacing;

using Vec = Eigen::Vector3d;

std::uint64_t key(std::uint32_t a, std::uint32_t b) {
  return static_cast<std::uint64_t>(a) << 32 | b;
}

struct Face {
  std::array<std::uint32_t, 3> v;
  Vec normal;  // unit, from the winding
};

// Seeds try pairs of this many nearest unused neighbours: enough on any surface, and noisy
// points that seed nothing stay cheap.
constexpr std::size_t kSeedNeighbors = 16;
// Front edges planned together: enough to keep every core busy, few enough to stay in cache.
constexpr std::size_t kPivotBatch = 2048;

struct Candidate {
  double angle;  // radians the ball turns about the edge to reach k, in [0, 2 pi)
  std::uint32_t k;
};
struct PivotPlan {
  std::vector<Candidate> candidates;
  std::vector<std::uint32_t> hood;  // every point within reach of the edge
};

// The mesh as it grows: faces, who owns each directed edge, and the front of open edges.
class Pivoter {
 public:
  Pivoter(const PointCloud& cloud, const BallPivotingOptions& o, const KdTree& tree)
      : cloud_(cloud), tree_(tree), min_cos_(o.min_normal_cos) {
    const std::size_t n = cloud.size();
    p_.resize(n);
    n_.resize(n);
    usable_.assign(n, 0);
    used_.assign(n, 0);
    open_.assign(n, 0);
    out_edges_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      p_[i] = cloud.points[i].cast<double>();
      n_[i] = cloud.normals[i].cast<double>();
      usable_[i] = is_finite(cloud.points[i]) && is_finite(cloud.normals[i]) && n_[i].norm() > 0;
      if (usable_[i]) n_[i].normalize();
    }
  }

  // One radius: the open edges left by smaller balls pivot again, then new seeds grow patches.
  void run(double r, const Progress& progress) {
    r_ = r;
    for (std::uint32_t f = 0; f < faces_.size(); ++f) {
      for (int e = 0; e < 3; ++e) {
        const std::uint32_t a = faces_[f].v[e], b = faces_[f].v[(e + 1) % 3];
        if (!has_edge(b, a)) front_.push_back(key(a, b));
      }
    }
    grow();
    for (std::uint32_t v = 0; v < p_.size(); ++v) {
      if (!usable_[v] || used_[v]) continue;
      if (v % 4096 == 0) progress.check_cancelled();
      if (seed(v)) {
        ++seeds_;
        grow();
      }
    }
  }

  BallPivotingResult finish() && {
    BallPivotingResult out;
    out.mesh.vertices = cloud_.points;
    if (cloud_.has_normals()) out.mesh.vertex_normals = cloud_.normals;
    if (cloud_.has_colors()) out.mesh.vertex_colors = cloud_.colors;
    out.mesh.vertex_extra = cloud_.extra;
    out.mesh.triangles.reserve(faces_.size());
    for (const Face& f : faces_) out.mesh.triangles.push_back(f.v);
    out.seeds = seeds_;
    for (std::size_t i = 0; i < p_.size(); ++i) out.unused += usable_[i] && !used_[i];
    for (std::uint32_t a = 0; a < out_edges_.size(); ++a) {
      for (const auto& edge : out_edges_[a]) out.boundary += !has_edge(edge.first, a);
    }
    return out;
  }

 private:
  bool agrees(const Vec& normal, std::uint32_t a, std::uint32_t b, std::uint32_t c) const {
    return normal.dot(n_[a]) > min_cos_ && normal.dot(n_[b]) > min_cos_ &&
           normal.dot(n_[c]) > min_cos_;
  }
  bool inner(std::uint32_t v) const { return used_[v] && open_[v] == 0; }
  // The face that owns the directed edge a -> b, if any (a vertex has a handful of edges).
  std::optional<std::uint32_t> face_of(std::uint32_t a, std::uint32_t b) const {
    for (const auto& [to, f] : out_edges_[a]) {
      if (to == b) return f;
    }
    return std::nullopt;
  }
  bool has_edge(std::uint32_t a, std::uint32_t b) const { return face_of(a, b).has_value(); }

  void add_face(std::uint32_t a, std::uint32_t b, std::uint32_t c, const Vec& normal) {
    const auto f = static_cast<std::uint32_t>(faces_.size());
    faces_.push_back({{a, b, c}, normal});
    const std::array<std::uint32_t, 3> v{a, b, c};
    for (int e = 0; e < 3; ++e) {
      const std::uint32_t s = v[e], t = v[(e + 1) % 3];
      out_edges_[s].emplace_back(t, f);
      if (has_edge(t, s)) {
        --open_[s], --open_[t];
      } else {
        ++open_[s], ++open_[t];
        front_.push_back(key(s, t));
      }
      used_[s] = 1;
    }
  }

  // Pivots the ball over every open edge of the front until none is left. Batches of the front
  // are planned in parallel (geometry only), then applied in front order against the mesh as it
  // is then: the same faces as pivoting one edge at a time.
  void grow() {
    while (!front_.empty()) {
      batch_.clear();
      while (!front_.empty() && batch_.size() < kPivotBatch) {
        const std::uint64_t k = front_.front();
        front_.pop_front();
        if (!has_edge(static_cast<std::uint32_t>(k), static_cast<std::uint32_t>(k >> 32))) {
          batch_.push_back(k);
        }
      }
      if (plans_.size() < batch_.size()) plans_.resize(batch_.size());
      parallel_for(batch_.size(), 8, [&](std::size_t lo, std::size_t hi) {
        std::vector<Neighbor> hood;
        for (std::size_t i = lo; i < hi; ++i) plan(batch_[i], hood, plans_[i]);
      });
      for (std::size_t i = 0; i < batch_.size(); ++i) apply(batch_[i], plans_[i]);
    }
  }

  // The ball resting on the face of edge a -> b rolls over the edge: every point it could rest
  // on (geometry alone, at the angle it turns to reach it) and every point near enough to sit
  // inside one of those balls.
  void plan(std::uint64_t edge, std::vector<Neighbor>& hood, PivotPlan& out) const {
    out.candidates.clear();
    out.hood.clear();
    const auto a = static_cast<std::uint32_t>(edge >> 32), b = static_cast<std::uint32_t>(edge);
    const Face& face = faces_[*face_of(a, b)];
    const std::optional<Vec> c =
        ball_center(p_[face.v[0]], p_[face.v[1]], p_[face.v[2]], face.normal, r_);
    if (!c) return;
    const Vec m = (p_[a] + p_[b]) / 2, axis = (p_[b] - p_[a]).normalized();
    const Vec u = *c - m;
    const std::uint32_t opposite = face.v[0] ^ face.v[1] ^ face.v[2] ^ a ^ b;
    // A ball through a and b has its centre sqrt(r^2 - |ab|^2 / 4) from m, so every point on or
    // in it is within r of that (plus a rounding margin) from m.
    const double reach =
        (r_ + std::sqrt(std::max(0.0, r_ * r_ - (p_[b] - p_[a]).squaredNorm() / 4))) * (1 + 1e-6);
    tree_.within_unsorted(m.cast<float>(), static_cast<float>(reach), hood);
    for (const Neighbor& nb : hood) {
      const auto k = static_cast<std::uint32_t>(nb.index);
      out.hood.push_back(k);
      if (k == a || k == b || k == opposite || !usable_[k]) continue;
      const Vec normal = (p_[a] - p_[b]).cross(p_[k] - p_[b]).normalized();
      if (!normal.allFinite() || !agrees(normal, a, b, k)) continue;
      const std::optional<Vec> ck = ball_center(p_[b], p_[a], p_[k], normal, r_);
      if (!ck) continue;
      const Vec v = *ck - m;
      double angle = std::atan2(u.cross(v).dot(axis), u.dot(v));
      if (angle < 0) angle += 2 * M_PI;
      out.candidates.push_back({angle, k});
    }
  }

  // The first point the ball touches that is not inside the surface makes the face (b, a, k),
  // unless that would break the surface (an edge used twice, a point inside the last ball).
  void apply(std::uint64_t edge, const PivotPlan& plan) {
    const auto a = static_cast<std::uint32_t>(edge >> 32), b = static_cast<std::uint32_t>(edge);
    if (has_edge(b, a)) return;  // closed since it was queued
    double best_angle = 10;
    std::uint32_t best = 0;
    for (const Candidate& cand : plan.candidates) {
      if (inner(cand.k)) continue;
      if (cand.angle < best_angle || (cand.angle == best_angle && cand.k < best)) {
        best_angle = cand.angle, best = cand.k;
      }
    }
    if (best_angle > 2 * M_PI) return;  // nothing to roll onto: a border, for this radius
    if (has_edge(a, best) || has_edge(best, b)) return;  // an edge already used that way
    const Vec normal = (p_[a] - p_[b]).cross(p_[best] - p_[b]).normalized();
    const Vec center = *ball_center(p_[b], p_[a], p_[best], normal, r_);
    // The ball's last position must hold no other point (on noisy data it can pass through some
    // it could not rest on); every point within r of it is in the plan's hood.
    const double inside = r_ * r_ * (1 - 1e-6);
    for (const std::uint32_t k : plan.hood) {
      if (k != a && k != b && k != best && (p_[k] - center).squaredNorm() < inside) return;
    }
    add_face(b, a, best, normal);
  }

  // A first triangle on unused points around v whose ball holds no other point: pairs of its
  // kSeedNeighbors nearest unused neighbours, nearest first.
  bool seed(std::uint32_t v) {
    tree_.search(cloud_.points[v], Neighborhood::within(static_cast<float>(2 * r_)), hood_);
    std::vector<std::uint32_t>& near = near_;  // reused: seeds are tried at every unused point
    near.clear();
    const double r2 = r_ * r_;
    for (const Neighbor& nb : hood_) {
      const auto k = static_cast<std::uint32_t>(nb.index);
      // Next to the surface already made: a point the pivoting left out (noise off the sheet, or
      // a hole's rim the larger balls re-pivot), not a new patch.
      if (used_[k] && nb.squared_distance < r2) return false;
      if (k != v && usable_[k] && !used_[k] && near.size() < kSeedNeighbors) near.push_back(k);
    }
    // Empty: nothing strictly inside (points on the sphere, as on a grid, are allowed). Every
    // point within r of a centre within r of v is in hood_.
    const double inside = r_ * r_ * (1 - 1e-6);
    const auto empty = [&](const Vec& c, std::uint32_t q, std::uint32_t s) {
      return std::none_of(hood_.begin(), hood_.end(), [&](const Neighbor& n) {
        return n.index != v && n.index != q && n.index != s &&
               (p_[n.index] - c).squaredNorm() < inside;
      });
    };
    for (std::size_t i = 0; i < near.size(); ++i) {
      for (std::size_t j = i + 1; j < near.size(); ++j) {
        std::uint32_t q = near[i], s = near[j];
        Vec normal = (p_[q] - p_[v]).cross(p_[s] - p_[v]);
        if (normal.dot(n_[v]) < 0) std::swap(q, s), normal = -normal;
        normal.normalize();
        if (!normal.allFinite() || !agrees(normal, v, q, s)) continue;
        const std::optional<Vec> c = ball_center(p_[v], p_[q], p_[s], normal, r_);
        if (!c || !empty(*c, q, s)) continue;
        add_face(v, q, s, normal);
        return true;
      }
    }
    return false;
  }

  const PointCloud& cloud_;
  const KdTree& tree_;
  double min_cos_;
  double r_ = 0;
  std::vector<Vec> p_, n_;
  std::vector<char> usable_, used_;
  std::vector<std::uint32_t> open_;  // per vertex: its edges with one face
  std::vector<Face> faces_;
  // Per vertex a, its directed edges a -> b and the face owning each.
  std::vector<std::vector<std::pair<std::uint32_t, std::uint32_t>>> out_edges_;
  std::deque<std::uint64_t> front_;
  std::vector<std::uint64_t> batch_;
  std::vector<PivotPlan> plans_;
  std::vector<Neighbor> hood_;
  std::vector<std::uint32_t> near_;
  std::size_t seeds_ = 0;
};

}  // namespace

BallPivotingResult ball_pivoting(const PointCloud& cloud, const BallPivotingOptions& o,
                                 const Progress& progress) {
  if (!cloud.has_normals()) {
    throw InvalidArgument("cloud",
                          "has no normals, which ball pivoting rolls on: compute them "
                          "first (features.normals, `cloudforge normals`)");
  }
  if (!(o.min_normal_cos >= -1 && o.min_normal_cos < 1)) {
    throw InvalidArgument("min_normal_cos", "must be in [-1, 1)");
  }
  std::size_t finite = 0;
  for (const auto& p : cloud.points) finite += is_finite(p);
  if (finite < 3) {
    throw InvalidArgument("cloud", "has " + std::to_string(finite) +
                                       " finite points; ball pivoting needs at least 3");
  }
  const KdTree tree(cloud.points);
  std::vector<double> radii = o.radii;
  if (radii.empty()) {
    if (o.auto_balls < 1 || o.auto_balls > 12) {
      throw InvalidArgument("auto_balls", "must be in [1, 12]");
    }
    const double s = mean_spacing(cloud, tree);
    if (!(s > 0)) {
      throw InvalidArgument("cloud",
                            "has a mean nearest-neighbour spacing of 0 (duplicate points): merge "
                            "them first (filters.voxel) or give the radii");
    }
    for (std::size_t i = 0; i < o.auto_balls; ++i) {
      radii.push_back(s * static_cast<double>(1u << i));
    }
  }
  const double diagonal = finite_diagonal(cloud);
  for (std::size_t i = 0; i < radii.size(); ++i) {
    if (!(radii[i] > 0) || !std::isfinite(radii[i]) || (i > 0 && !(radii[i] > radii[i - 1]))) {
      throw InvalidArgument("radii", "must be finite, > 0 metres and increasing");
    }
    // A ball wider than the cloud touches every point: the cost grows with the radius squared.
    if (radii[i] > diagonal) {
      throw InvalidArgument("radii", std::to_string(radii[i]) +
                                         " m is larger than the cloud's bounding-box diagonal (" +
                                         std::to_string(diagonal) + " m)");
    }
    if (radii[i] < 1e-6 * diagonal) {
      throw InvalidArgument("radii", std::to_string(radii[i]) +
                                         " m is below a millionth of the cloud's diagonal (" +
                                         std::to_string(diagonal) + " m)");
    }
  }
  Pivoter pivoter(cloud, o, tree);
  for (std::size_t i = 0; i < radii.size(); ++i) {
    pivoter.run(radii[i],
                progress.part(static_cast<double>(i) / static_cast<double>(radii.size()),
                              static_cast<double>(i + 1) / static_cast<double>(radii.size())));
  }
  BallPivotingResult out = std::move(pivoter).finish();
  out.radii = radii;
  out.flipped_normals = flipped_share(cloud, tree);
  return out;
}

}  // namespace cloudforge
