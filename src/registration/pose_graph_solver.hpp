#pragma once
// One Ceres solve of a pose graph over a chosen set of edges (internal to registration/).
#include <cstddef>
#include <span>
#include <vector>

#include <Eigen/Geometry>

#include "cloudforge/registration/pose_graph.hpp"

namespace cloudforge::registration::detail {

// The rotation vector and translation of prediction * measurement^-1 (a motion on the left, in
// the `to` frame): the 6-vector the information matrix weighs.
Vector6d edge_error(const PoseGraphEdge& edge, const Eigen::Isometry3d& from_pose,
                    const Eigen::Isometry3d& to_pose);

// trace(translation block) / 3: the point count of a point-to-point information matrix.
double edge_point_weight(const Matrix6d& information);

// The nodes that graph.edges[i], i in `edges`, do not link to `reference`, ascending.
std::vector<std::size_t> unconnected_nodes(const PoseGraph& graph,
                                           std::span<const std::size_t> edges,
                                           std::size_t reference);

struct SolveOutcome {
  std::vector<Eigen::Isometry3d> poses;
  std::vector<std::size_t> unconnected;  // nodes outside the reference's component
  double initial_cost = 0, final_cost = 0;
  std::size_t iterations = 0;
  bool converged = false;
};

// Solves over graph.edges[i] for i in `edges`, starting from `start`. The reference node, and the
// first node of every component without it, stay fixed (bit for bit).
SolveOutcome solve_pose_graph(const PoseGraph& graph, std::span<const std::size_t> edges,
                              std::span<const Eigen::Isometry3d> start,
                              const PoseGraphOptions& options);

}  // namespace cloudforge::registration::detail
