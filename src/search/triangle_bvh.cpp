#include "cloudforge/search/triangle_bvh.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <utility>

#include "cloudforge/core/error.hpp"

namespace cloudforge {
namespace {

constexpr std::size_t kLeafSize = 4;      // a node this small is always a leaf
constexpr std::size_t kMaxLeafSize = 16;  // larger leaves only when splitting cannot help
constexpr int kMaxDepth = 60;             // keeps the traversal stacks below fixed bounds
constexpr int kBins = 16;                 // SAH candidate planes per axis
// Barycentric slack so that rays through a shared edge cannot slip between its two triangles.
constexpr double kEdgeSlack = 1e-12;

struct Box {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity());
  void grow(const Eigen::Vector3d& p) { lo = lo.cwiseMin(p), hi = hi.cwiseMax(p); }
  void grow(const Box& b) { lo = lo.cwiseMin(b.lo), hi = hi.cwiseMax(b.hi); }
  double area() const {
    const Eigen::Vector3d e = (hi - lo).cwiseMax(0.0);
    return 2 * (e.x() * e.y() + e.y() * e.z() + e.z() * e.x());
  }
};

struct Tri {
  Eigen::Vector3d a, b, c, normal;
  std::uint32_t index;  // in the mesh
};

// Interior nodes (count 0) have their left child right after them and the right at `first`.
struct Node {
  Box box;
  std::uint32_t first = 0, count = 0;
};

// Squared distance from p to the box (0 inside).
double box_distance2(const Box& b, const Eigen::Vector3d& p) {
  const Eigen::Vector3d d = (b.lo - p).cwiseMax(p - b.hi).cwiseMax(0.0);
  return d.squaredNorm();
}

// Slab test: whether the ray meets the box at some t in [0, t_max]; `t_near` is where it enters.
bool ray_box(const Box& b, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
             const Eigen::Vector3d& inv, double t_max, double& t_near) {
  double t0 = 0, t1 = t_max;
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0) {
      if (o[a] < b.lo[a] || o[a] > b.hi[a]) return false;
      continue;
    }
    double ta = (b.lo[a] - o[a]) * inv[a], tb = (b.hi[a] - o[a]) * inv[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  t_near = t0;
  return true;
}

// Moller-Trumbore: sets t, u, v when the ray meets the triangle at t > 0.
bool ray_triangle(const Tri& tri, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double& t,
                  double& u, double& v) {
  const Eigen::Vector3d e1 = tri.b - tri.a, e2 = tri.c - tri.a;
  const Eigen::Vector3d pvec = d.cross(e2);
  const double det = e1.dot(pvec);
  if (det == 0) return false;  // parallel to the plane
  const double inv_det = 1.0 / det;
  const Eigen::Vector3d tvec = o - tri.a;
  u = tvec.dot(pvec) * inv_det;
  if (u < -kEdgeSlack || u > 1 + kEdgeSlack) return false;
  const Eigen::Vector3d qvec = tvec.cross(e1);
  v = d.dot(qvec) * inv_det;
  if (v < -kEdgeSlack || u + v > 1 + kEdgeSlack) return false;
  t = e2.dot(qvec) * inv_det;
  return t > 0;
}

Eigen::Vector3d closest_on_segment(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                   const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  if (len2 == 0) return a;
  return a + std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) * ab;
}

struct Builder {
  std::vector<std::uint32_t> order;  // triangles (positions in the input list) in leaf order
  std::vector<Box> boxes;            // per triangle, permuted with order
  std::vector<Eigen::Vector3d> centres;
  std::vector<Node>& nodes;

  std::uint32_t build(std::size_t begin, std::size_t end, int depth) {
    const std::uint32_t self = static_cast<std::uint32_t>(nodes.size());
    nodes.emplace_back();
    Box box, centre_box;
    for (std::size_t i = begin; i < end; ++i) box.grow(boxes[i]), centre_box.grow(centres[i]);
    nodes[self].box = box;
    const std::size_t count = end - begin;
    const auto leaf = [&] {
      nodes[self].first = static_cast<std::uint32_t>(begin);
      nodes[self].count = static_cast<std::uint32_t>(count);
      return self;
    };
    if (count <= kLeafSize || depth >= kMaxDepth) return leaf();

    // Binned SAH over the centroids: cost = left count * left area + right count * right area.
    double best_cost = std::numeric_limits<double>::infinity();
    int best_axis = -1, best_plane = 0;
    for (int axis = 0; axis < 3; ++axis) {
      const double lo = centre_box.lo[axis], extent = centre_box.hi[axis] - lo;
      if (!(extent > 0)) continue;
      std::array<Box, kBins> bin_box;
      std::array<std::size_t, kBins> bin_count{};
      for (std::size_t i = begin; i < end; ++i) {
        const int b = bin_of(centres[i][axis], lo, extent);
        ++bin_count[b];
        bin_box[b].grow(boxes[i]);
      }
      std::array<double, kBins> right_cost{};
      Box right;
      std::size_t right_n = 0;
      for (int b = kBins - 1; b > 0; --b) {
        right.grow(bin_box[b]);
        right_n += bin_count[b];
        right_cost[b] = static_cast<double>(right_n) * right.area();
      }
      Box left;
      std::size_t left_n = 0;
      for (int plane = 1; plane < kBins; ++plane) {
        left.grow(bin_box[plane - 1]);
        left_n += bin_count[plane - 1];
        if (left_n == 0 || left_n == count) continue;
        const double cost = static_cast<double>(left_n) * left.area() + right_cost[plane];
        if (cost < best_cost) best_cost = cost, best_axis = axis, best_plane = plane;
      }
    }
    std::size_t mid;
    if (best_axis < 0) {
      // Every centroid in one place: no plane separates them; halve the range if it is large.
      if (count <= kMaxLeafSize) return leaf();
      mid = begin + count / 2;
    } else {
      // Splitting costs one traversal step (about one triangle test) plus the children's tests.
      const double area = box.area();
      if (count <= kMaxLeafSize && area > 0 && 1 + best_cost / area >= static_cast<double>(count)) {
        return leaf();
      }
      const double lo = centre_box.lo[best_axis];
      const double extent = centre_box.hi[best_axis] - lo;
      mid = begin;
      for (std::size_t i = begin; i < end; ++i) {
        if (bin_of(centres[i][best_axis], lo, extent) < best_plane) swap_items(i, mid++);
      }
    }
    build(begin, mid, depth + 1);
    const std::uint32_t right_child = build(mid, end, depth + 1);
    nodes[self].first = right_child;
    return self;
  }

  static int bin_of(double c, double lo, double extent) {
    return std::min(kBins - 1, static_cast<int>((c - lo) / extent * kBins));
  }
  void swap_items(std::size_t i, std::size_t j) {
    std::swap(order[i], order[j]);
    std::swap(boxes[i], boxes[j]);
    std::swap(centres[i], centres[j]);
  }
};

void check_finite(const Eigen::Vector3d& v, const char* what) {
  if (!v.allFinite()) throw InvalidArgument(what, "must be finite");
}

}  // namespace

struct TriangleBvh::Impl {
  std::vector<Tri> tris;  // in leaf order
  std::vector<Node> nodes;
};

TriangleBvh::TriangleBvh(const TriangleMesh& mesh) : impl_(std::make_unique<Impl>()) {
  const std::size_t nv = mesh.vertices.size();
  std::vector<Tri> tris;
  Builder builder{{}, {}, {}, impl_->nodes};
  // Reserved up front: on a large mesh the build is bound by writing fresh memory.
  const std::size_t n = mesh.triangles.size();
  tris.reserve(n), builder.order.reserve(n), builder.boxes.reserve(n), builder.centres.reserve(n);
  impl_->nodes.reserve(2 * (n / kLeafSize + 1));
  Box all;
  for (std::size_t t = 0; t < n; ++t) {
    const Triangle& f = mesh.triangles[t];
    for (std::uint32_t v : f) {
      if (v >= nv) {
        throw InvalidArgument("triangles", "triangle " + std::to_string(t) + " uses vertex " +
                                               std::to_string(v) + " but the mesh has " +
                                               std::to_string(nv) + " vertices");
      }
    }
    Tri tri{mesh.vertices[f[0]].cast<double>(), mesh.vertices[f[1]].cast<double>(),
            mesh.vertices[f[2]].cast<double>(), Eigen::Vector3d::Zero(),
            static_cast<std::uint32_t>(t)};
    const Eigen::Vector3d cross = (tri.b - tri.a).cross(tri.c - tri.a);
    const double longest2 = std::max({(tri.b - tri.a).squaredNorm(), (tri.c - tri.a).squaredNorm(),
                                      (tri.c - tri.b).squaredNorm()});
    // Zero area (within rounding of the longest edge) or NaN/inf corners: nothing to hit.
    if (!(cross.norm() > 1e-14 * longest2) || !cross.allFinite()) continue;
    tri.normal = cross.normalized();
    Box b;
    b.grow(tri.a), b.grow(tri.b), b.grow(tri.c);
    all.grow(b);
    builder.order.push_back(static_cast<std::uint32_t>(tris.size()));
    tris.push_back(tri);
    builder.boxes.push_back(b);
    builder.centres.push_back((tri.a + tri.b + tri.c) / 3.0);
  }
  if (tris.empty()) {
    throw InvalidArgument("mesh", "has no triangle with a nonzero area to index");
  }
  builder.build(0, tris.size(), 0);
  impl_->tris.reserve(tris.size());
  for (std::uint32_t k : builder.order) impl_->tris.push_back(tris[k]);
  // Pad every box a little so rounding in the slab test never culls a hit the triangle test finds.
  const double pad = 1e-9 * (all.hi - all.lo).norm() + 1e-300;
  for (Node& node : impl_->nodes) node.box.lo.array() -= pad, node.box.hi.array() += pad;
}

TriangleBvh::~TriangleBvh() = default;
TriangleBvh::TriangleBvh(TriangleBvh&&) noexcept = default;
TriangleBvh& TriangleBvh::operator=(TriangleBvh&&) noexcept = default;

std::size_t TriangleBvh::size() const {
  return impl_->tris.size();
}

std::optional<RayHit> TriangleBvh::intersect(const Eigen::Vector3d& origin,
                                             const Eigen::Vector3d& direction, double t_max) const {
  check_finite(origin, "origin");
  check_finite(direction, "direction");
  if (direction.squaredNorm() == 0) throw InvalidArgument("direction", "must not be zero");
  if (std::isnan(t_max)) throw InvalidArgument("t_max", "must not be NaN");
  const Eigen::Vector3d inv = direction.cwiseInverse();
  std::optional<RayHit> best;
  double best_t = t_max;
  std::array<std::pair<std::uint32_t, double>, 2 * kMaxDepth + 4> stack;
  std::size_t top = 0;
  double t_root = 0;
  if (!ray_box(impl_->nodes[0].box, origin, direction, inv, best_t, t_root)) return best;
  stack[top++] = {0, t_root};
  while (top > 0) {
    const auto [index, t_near] = stack[--top];
    if (t_near > best_t) continue;
    const Node& node = impl_->nodes[index];
    if (node.count > 0) {
      for (std::uint32_t k = node.first; k < node.first + node.count; ++k) {
        const Tri& tri = impl_->tris[k];
        double t, u, v;
        if (!ray_triangle(tri, origin, direction, t, u, v) || t > best_t) continue;
        if (best && t == best_t && tri.index > best->triangle) continue;
        best_t = t;
        best = RayHit{t, tri.index, tri.normal, u, v};
      }
      continue;
    }
    const std::uint32_t children[2] = {index + 1, node.first};
    double t_child[2];
    bool hit[2];
    for (int c = 0; c < 2; ++c) {
      hit[c] = ray_box(impl_->nodes[children[c]].box, origin, direction, inv, best_t, t_child[c]);
    }
    // The nearer child goes on top so it is searched first.
    const int first = (hit[0] && hit[1] && t_child[1] < t_child[0]) ? 1 : 0;
    for (int c : {1 - first, first}) {
      if (hit[c]) stack[top++] = {children[c], t_child[c]};
    }
  }
  return best;
}

ClosestPoint TriangleBvh::closest_point(const Eigen::Vector3d& p) const {
  check_finite(p, "point");
  ClosestPoint best;
  best.squared_distance = std::numeric_limits<double>::infinity();
  std::array<std::pair<std::uint32_t, double>, 2 * kMaxDepth + 4> stack;
  std::size_t top = 0;
  stack[top++] = {0, box_distance2(impl_->nodes[0].box, p)};
  while (top > 0) {
    const auto [index, bound] = stack[--top];
    if (bound > best.squared_distance) continue;
    const Node& node = impl_->nodes[index];
    if (node.count > 0) {
      for (std::uint32_t k = node.first; k < node.first + node.count; ++k) {
        const Tri& tri = impl_->tris[k];
        const Eigen::Vector3d q = closest_point_on_triangle(p, tri.a, tri.b, tri.c);
        const double d2 = (p - q).squaredNorm();
        if (d2 > best.squared_distance) continue;
        if (d2 == best.squared_distance && tri.index > best.triangle) continue;
        best = {q, tri.index, d2};
      }
      continue;
    }
    const std::uint32_t children[2] = {index + 1, node.first};
    const double d[2] = {box_distance2(impl_->nodes[children[0]].box, p),
                         box_distance2(impl_->nodes[children[1]].box, p)};
    const int first = d[1] < d[0] ? 1 : 0;
    for (int c : {1 - first, first}) {
      if (d[c] <= best.squared_distance) stack[top++] = {children[c], d[c]};
    }
  }
  return best;
}

Eigen::Vector3d closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                          const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  // Voronoi regions of the corners, then of the edges, else the face (barycentric tests).
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  if (ab.cross(ac).squaredNorm() == 0) {
    const Eigen::Vector3d candidates[3] = {closest_on_segment(p, a, b), closest_on_segment(p, b, c),
                                           closest_on_segment(p, c, a)};
    const Eigen::Vector3d* best = &candidates[0];
    for (const auto& q : candidates) {
      if ((p - q).squaredNorm() < (p - *best).squaredNorm()) best = &q;
    }
    return *best;
  }
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + (d1 / (d1 - d3)) * ab;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + (d2 / (d2 - d6)) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) {
    return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  }
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

}  // namespace cloudforge
