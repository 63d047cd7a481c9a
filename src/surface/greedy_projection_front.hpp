#pragma once
// The growing mesh of greedy_projection: per-point state, the fringe (each fringe point's open
// wedges, each between two front neighbours), the directed edges, and the two moves: a seed
// triangle on a free point, and the fan that fills a fringe point's wedges.
#include <cstdint>
#include <deque>
#include <vector>

#include <Eigen/Core>

#include "cloudforge/core/triangle_mesh.hpp"
#include "cloudforge/search/neighborhood.hpp"

namespace cloudforge::surface::detail {

inline constexpr std::uint32_t kNoPoint = 0xffffffffu;

enum class GreedyState : std::uint8_t { Unusable, Free, Fringe, Boundary, Completed };

struct GreedyLimits {
  double mu2 = 0;                       // mu squared
  double max_edge2 = 0;                 // search_radius squared, metres^2
  double min_normal_cos = 0;            // cos(maximum_surface_angle)
  bool signed_normals = false;          // normal_consistency
  double min_angle = 0, max_angle = 0;  // radians, the corner limits
};

struct GreedyInput {
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector3d> normals;  // unit for usable points
  std::vector<GreedyState> state;        // Unusable or Free
  NeighborLists hoods;                   // per point: its k nearest within search_radius
};

class GreedyFront {
 public:
  GreedyFront(const GreedyInput& input, const GreedyLimits& limits);

  // Starts a patch with a triangle on free point r and its nearest visible free neighbours;
  // false when none passes the limits (r stays free for other points' fans).
  bool seed(std::uint32_t r);
  // Fills the wedge of the next fringe point in the queue; false when the queue is empty.
  bool grow_once();

  const std::vector<Triangle>& triangles() const { return triangles_; }
  GreedyState state(std::uint32_t v) const { return state_[v]; }
  // Directed edges whose reverse is in no triangle.
  std::size_t boundary_edges() const;

 private:
  // One neighbour as seen from the point being processed: its tangent-plane position and angle.
  struct Seen {
    std::uint32_t index;
    Eigen::Vector2d uv;
    double angle;      // counter-clockwise from the wedge's start, radians in [0, 2 pi)
    double distance2;  // squared, metres^2
  };
  // An open side of a point v: v -> a and b -> v are in triangles, the fan before it runs
  // counter-clockwise up to b, the opening from b counter-clockwise to a.
  struct Wedge {
    std::uint32_t a, b;
  };
  struct Segment {
    Eigen::Vector2d a, b;
    std::uint32_t ia, ib;
  };

  // Tangent frame at r with normal `n`: u, v such that (u, v, n) is right-handed.
  void set_frame(std::uint32_t r, const Eigen::Vector3d& n);
  Eigen::Vector2d project(std::uint32_t v) const;
  // The squared distance threshold of r's new edges: min(search_radius, mu * nearest)^2.
  double threshold2(std::uint32_t r) const;
  bool normal_agrees(std::uint32_t r, std::uint32_t c) const;
  // The front edges of r's fringe neighbours, projected, into segments_.
  void collect_front(std::uint32_t r);
  // Whether the segment p -> q (projected, ends ip, iq) crosses no front edge.
  bool visible(const Eigen::Vector2d& p, std::uint32_t ip, const Eigen::Vector2d& q,
               std::uint32_t iq) const;
  bool has_edge(std::uint32_t from, std::uint32_t to) const;
  // The wedge of c whose b (or a) is `v`, or -1.
  int wedge_with_b(std::uint32_t c, std::uint32_t v) const;
  int wedge_with_a(std::uint32_t c, std::uint32_t v) const;
  // Whether the triangle corner (c, next, prev) lies strictly inside the opening of w.
  bool inside_opening(std::uint32_t c, const Wedge& w, std::uint32_t next,
                      std::uint32_t prev) const;
  // Adds the counter-clockwise triangle (x, y, z) when it passes every limit and keeps each
  // corner's single wedge; x is the point whose frame is current.
  bool try_triangle(std::uint32_t x, std::uint32_t y, std::uint32_t z);
  void add_triangle(std::uint32_t x, std::uint32_t y, std::uint32_t z);
  void fill_wedge(std::uint32_t r, Wedge w);

  const GreedyInput& in_;
  GreedyLimits limits_;
  std::vector<GreedyState> state_;
  std::vector<std::vector<Wedge>> wedges_;       // per point; most fringe points have one
  std::vector<Eigen::Vector3d> fan_normal_;      // sum of incident triangles' area normals
  std::vector<std::vector<std::uint32_t>> out_;  // per point: the ends of its directed edges
  std::vector<Triangle> triangles_;
  std::deque<std::uint32_t> queue_;
  // The current frame.
  Eigen::Vector3d origin_, u_, v_, n_;
  std::vector<Segment> segments_;
  std::vector<Seen> seen_, fan_;
  std::vector<Wedge> todo_;
};

}  // namespace cloudforge::surface::detail
