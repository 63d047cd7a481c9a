#include "surface/greedy_projection_front.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace cloudforge::surface::detail {
namespace {

constexpr double kTwoPi = 2 * std::numbers::pi;
// Seeds try pairs among this many nearest free neighbours: enough on any surface, cheap on noise.
constexpr std::size_t kSeedCandidates = 16;

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

// Whether the segments p-q and a-b cross at a point inside both.
bool segments_cross(const Eigen::Vector2d& p, const Eigen::Vector2d& q, const Eigen::Vector2d& a,
                    const Eigen::Vector2d& b) {
  const double d1 = cross2(q - p, a - p), d2 = cross2(q - p, b - p);
  const double d3 = cross2(b - a, p - a), d4 = cross2(b - a, q - a);
  return ((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0));
}

}  // namespace

GreedyFront::GreedyFront(const GreedyInput& input, const GreedyLimits& limits)
    : in_(input), limits_(limits), state_(input.state) {
  const std::size_t n = input.points.size();
  wedges_.resize(n);
  fan_normal_.assign(n, Eigen::Vector3d::Zero());
  out_.resize(n);
}

void GreedyFront::set_frame(std::uint32_t r, const Eigen::Vector3d& n) {
  origin_ = in_.points[r];
  n_ = n;
  u_ = n.unitOrthogonal();
  v_ = n.cross(u_);
}

Eigen::Vector2d GreedyFront::project(std::uint32_t v) const {
  const Eigen::Vector3d d = in_.points[v] - origin_;
  return {d.dot(u_), d.dot(v_)};
}

double GreedyFront::threshold2(std::uint32_t r) const {
  for (const Neighbor& nb : in_.hoods.of(r)) {
    if (nb.squared_distance > 0) {
      return std::min(limits_.max_edge2, limits_.mu2 * static_cast<double>(nb.squared_distance));
    }
  }
  return 0;
}

bool GreedyFront::normal_agrees(std::uint32_t r, std::uint32_t c) const {
  const double cosine = in_.normals[r].dot(in_.normals[c]);
  return (limits_.signed_normals ? cosine : std::abs(cosine)) >= limits_.min_normal_cos;
}

void GreedyFront::collect_front(std::uint32_t r) {
  segments_.clear();
  for (const Neighbor& nb : in_.hoods.of(r)) {
    const std::uint32_t f = nb.index;
    if (f == r || (state_[f] != GreedyState::Fringe && state_[f] != GreedyState::Boundary) ||
        !normal_agrees(r, f)) {
      continue;
    }
    const Eigen::Vector2d at = project(f);
    for (const Wedge& w : wedges_[f]) {
      segments_.push_back({at, project(w.a), f, w.a});
      segments_.push_back({at, project(w.b), f, w.b});
    }
  }
}

bool GreedyFront::visible(const Eigen::Vector2d& p, std::uint32_t ip, const Eigen::Vector2d& q,
                          std::uint32_t iq) const {
  return std::none_of(segments_.begin(), segments_.end(), [&](const Segment& s) {
    return s.ia != ip && s.ia != iq && s.ib != ip && s.ib != iq && segments_cross(p, q, s.a, s.b);
  });
}

bool GreedyFront::has_edge(std::uint32_t from, std::uint32_t to) const {
  const auto& o = out_[from];
  return std::find(o.begin(), o.end(), to) != o.end();
}

int GreedyFront::wedge_with_b(std::uint32_t c, std::uint32_t v) const {
  for (std::size_t i = 0; i < wedges_[c].size(); ++i) {
    if (wedges_[c][i].b == v) return static_cast<int>(i);
  }
  return -1;
}

int GreedyFront::wedge_with_a(std::uint32_t c, std::uint32_t v) const {
  for (std::size_t i = 0; i < wedges_[c].size(); ++i) {
    if (wedges_[c][i].a == v) return static_cast<int>(i);
  }
  return -1;
}

bool GreedyFront::inside_opening(std::uint32_t c, const Wedge& w, std::uint32_t next,
                                 std::uint32_t prev) const {
  const Eigen::Vector3d n = fan_normal_[c].normalized();
  const Eigen::Vector3d u = n.unitOrthogonal(), v = n.cross(u);
  const auto angle = [&](std::uint32_t q) {
    const Eigen::Vector3d d = in_.points[q] - in_.points[c];
    return std::atan2(d.dot(v), d.dot(u));
  };
  const double base = angle(w.b);
  const auto from_b = [&](std::uint32_t q) {
    const double t = angle(q) - base;
    return t < 0 ? t + kTwoPi : t;
  };
  const double tn = from_b(next), tp = from_b(prev), ta = from_b(w.a);
  return 0 < tn && tn < tp && tp < ta;
}

bool GreedyFront::try_triangle(std::uint32_t x, std::uint32_t y, std::uint32_t z) {
  const std::uint32_t v[3] = {x, y, z};
  const Eigen::Vector3d& px = in_.points[x];
  const Eigen::Vector3d& py = in_.points[y];
  const Eigen::Vector3d& pz = in_.points[z];
  const Eigen::Vector3d e[3] = {py - px, pz - py, px - pz};  // edge i leaves corner i
  for (const auto& d : e) {
    if (!(d.squaredNorm() <= limits_.max_edge2)) return false;
  }
  const Eigen::Vector3d area = e[0].cross(-e[2]);
  if (!(area.dot(n_) > 0)) return false;  // folded over in the frame (or degenerate)
  // Corner i lies between edge i and the reverse of edge i - 1. A triangle whose three sides
  // are open edges already closes a three-sided hole: it is added whatever its angles.
  const bool closes_hole = has_edge(y, x) && has_edge(z, y) && has_edge(x, z);
  for (int i = 0; i < 3 && !closes_hole; ++i) {
    const Eigen::Vector3d& a = e[i];
    const Eigen::Vector3d b = -e[(i + 2) % 3];
    const double angle = std::atan2(a.cross(b).norm(), a.dot(b));
    if (angle < limits_.min_angle) return false;
    if (angle > limits_.max_angle) return false;
  }
  for (int i = 0; i < 3; ++i) {
    const std::uint32_t c = v[i], next = v[(i + 1) % 3], prev = v[(i + 2) % 3];
    if (has_edge(c, next)) return false;  // that side is taken: a third triangle on the edge
    const GreedyState s = state_[c];
    if (s == GreedyState::Free) continue;
    if (s == GreedyState::Unusable || wedges_[c].empty()) return false;
    // At a fringe corner the triangle continues a fan on one side of an opening, closes it, or
    // (one opening only) splits it in two; and faces the way the fan does.
    const int ib = wedge_with_b(c, next), ia = wedge_with_a(c, prev);
    if (ib >= 0 && ia >= 0 && ib != ia) return false;
    if (ib < 0 && ia < 0 &&
        (wedges_[c].size() != 1 || !inside_opening(c, wedges_[c][0], next, prev))) {
      return false;
    }
    if (!(fan_normal_[c].dot(area) > 0)) return false;
  }
  const Eigen::Vector2d qx = project(x), qy = project(y), qz = project(z);
  if (!visible(qy, y, qz, z) || !visible(qx, x, qy, y) || !visible(qx, x, qz, z)) return false;
  add_triangle(x, y, z);
  return true;
}

void GreedyFront::add_triangle(std::uint32_t x, std::uint32_t y, std::uint32_t z) {
  const std::uint32_t v[3] = {x, y, z};
  const Eigen::Vector3d area = (in_.points[y] - in_.points[x]).cross(in_.points[z] - in_.points[x]);
  triangles_.push_back({x, y, z});
  for (int i = 0; i < 3; ++i) {
    const std::uint32_t c = v[i], next = v[(i + 1) % 3], prev = v[(i + 2) % 3];
    out_[c].push_back(next);
    fan_normal_[c] += area;
    auto& ws = wedges_[c];
    if (state_[c] == GreedyState::Free) {
      ws.push_back({next, prev});
      state_[c] = GreedyState::Fringe;
      queue_.push_back(c);
      continue;
    }
    const int ib = wedge_with_b(c, next), ia = wedge_with_a(c, prev);
    if (ib >= 0 && ib == ia) {
      ws.erase(ws.begin() + ib);
    } else if (ib >= 0) {
      ws[ib].b = prev;
    } else if (ia >= 0) {
      ws[ia].a = next;
    } else {
      const Wedge w = ws[0];
      ws = {{next, w.b}, {w.a, prev}};
    }
    if (ws.empty()) {
      state_[c] = GreedyState::Completed;
    } else if (state_[c] == GreedyState::Boundary) {
      // Its openings changed: worth another fan.
      state_[c] = GreedyState::Fringe;
      queue_.push_back(c);
    }
  }
}

bool GreedyFront::seed(std::uint32_t r) {
  if (state_[r] != GreedyState::Free) return false;
  set_frame(r, in_.normals[r]);
  const double t2 = threshold2(r);
  collect_front(r);
  std::vector<std::uint32_t> near;
  for (const Neighbor& nb : in_.hoods.of(r)) {
    const std::uint32_t c = nb.index;
    if (c == r || !(nb.squared_distance > 0) || nb.squared_distance > t2 ||
        state_[c] != GreedyState::Free || !normal_agrees(r, c) ||
        !visible(Eigen::Vector2d::Zero(), r, project(c), c)) {
      continue;
    }
    near.push_back(c);
    if (near.size() == kSeedCandidates) break;
  }
  for (std::size_t i = 0; i < near.size(); ++i) {
    for (std::size_t j = i + 1; j < near.size(); ++j) {
      std::uint32_t y = near[i], z = near[j];
      const Eigen::Vector3d& p = in_.points[r];
      if ((in_.points[y] - p).cross(in_.points[z] - p).dot(n_) < 0) std::swap(y, z);
      if (try_triangle(r, y, z)) return true;
    }
  }
  return false;
}

bool GreedyFront::grow_once() {
  while (!queue_.empty()) {
    const std::uint32_t r = queue_.front();
    queue_.pop_front();
    if (state_[r] != GreedyState::Fringe) continue;
    todo_ = wedges_[r];
    for (const Wedge& w : todo_) {
      const int i = wedge_with_b(r, w.b);
      if (i >= 0 && wedges_[r][i].a == w.a) fill_wedge(r, w);
    }
    if (state_[r] == GreedyState::Fringe) state_[r] = GreedyState::Boundary;
    return true;
  }
  return false;
}

void GreedyFront::fill_wedge(std::uint32_t r, Wedge w) {
  const std::uint32_t a = w.a, b = w.b;
  // The frame faces the way the mesh around r does (a flipped normal is flipped back).
  const Eigen::Vector3d& normal = in_.normals[r];
  set_frame(r, fan_normal_[r].dot(normal) < 0 ? Eigen::Vector3d(-normal) : normal);
  const double t2 = threshold2(r);
  collect_front(r);
  const Eigen::Vector2d qa = project(a), qb = project(b);
  const double base = std::atan2(qb.y(), qb.x());
  const auto angle_of = [&](const Eigen::Vector2d& q) {
    double t = std::atan2(q.y(), q.x()) - base;
    if (t < 0) t += kTwoPi;
    return t >= kTwoPi ? t - kTwoPi : t;
  };
  const double wedge = angle_of(qa);
  if (!(wedge > 0)) return;
  seen_.clear();
  for (const Neighbor& nb : in_.hoods.of(r)) {
    const std::uint32_t c = nb.index;
    if (c == r || c == a || c == b || !(nb.squared_distance > 0) || nb.squared_distance > t2) {
      continue;
    }
    const GreedyState s = state_[c];
    if (s == GreedyState::Unusable || s == GreedyState::Completed || !normal_agrees(r, c)) {
      continue;
    }
    const Eigen::Vector2d q = project(c);
    const double angle = angle_of(q);
    if (!(angle > 0 && angle < wedge) || !visible(Eigen::Vector2d::Zero(), r, q, c)) continue;
    seen_.push_back({c, q, angle, static_cast<double>(nb.squared_distance)});
  }
  std::sort(seen_.begin(), seen_.end(), [](const Seen& l, const Seen& m) {
    return l.angle != m.angle ? l.angle < m.angle : l.index < m.index;
  });
  seen_.push_back({a, qa, wedge, (in_.points[a] - origin_).squaredNorm()});
  // Skinny pairs (closer in angle than the minimum) keep the nearer point: the farther one lies
  // beyond the new edge and stays free for a later fan. The wedge's ends always stay.
  fan_.clear();
  fan_.push_back({b, qb, 0, (in_.points[b] - origin_).squaredNorm()});
  for (const Seen& s : seen_) {
    const bool end = s.index == a;
    bool keep = true;
    while (fan_.size() > 1 && s.angle - fan_.back().angle < limits_.min_angle) {
      if (!end && fan_.back().distance2 <= s.distance2) {
        keep = false;
        break;
      }
      fan_.pop_back();
    }
    if (keep && (end || s.angle >= limits_.min_angle)) fan_.push_back(s);
  }
  // Fan counter-clockwise from b, then clockwise from a; what is left between is a gap. A point
  // that fails may be passed over when it lies beyond the next triangle's outer edge.
  const auto beyond = [&](std::size_t from, std::size_t to, std::size_t k) {
    return cross2(fan_[to].uv - fan_[from].uv, fan_[k].uv - fan_[from].uv) <= 0;
  };
  std::size_t last = 0;
  for (bool added = true; added && last + 1 < fan_.size();) {
    added = false;
    for (std::size_t j = last + 1; j < fan_.size(); ++j) {
      // (The wedge's far end is always tried: the triangle may close a hole.)
      if (fan_[j].angle - fan_[last].angle >= limits_.max_angle && j + 1 < fan_.size()) break;
      if (j > last + 1 && !beyond(last, j, j - 1)) break;
      if (try_triangle(r, fan_[last].index, fan_[j].index)) {
        last = j;
        added = true;
        break;
      }
    }
  }
  std::size_t first = fan_.size() - 1;
  for (bool added = true; added && first > last;) {
    added = false;
    for (std::size_t j = first;
         j-- > last && fan_[first].angle - fan_[j].angle < limits_.max_angle;) {
      if (j + 1 < first && !beyond(j, first, j + 1)) break;
      if (try_triangle(r, fan_[j].index, fan_[first].index)) {
        first = j;
        added = true;
        break;
      }
    }
  }
}

std::size_t GreedyFront::boundary_edges() const {
  std::size_t open = 0;
  for (std::uint32_t v = 0; v < out_.size(); ++v) {
    for (const std::uint32_t w : out_[v]) open += !has_edge(w, v);
  }
  return open;
}

}  // namespace cloudforge::surface::detail
