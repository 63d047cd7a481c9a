#pragma once
// A pose graph over many scans (nodes: scan poses; edges: pairwise registrations with their
// information matrices), optimised by Ceres with robust loop closures, then the loop closures that
// still disagree are pruned and the graph optimised again.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Geometry>

#include "cloudforge/core/named_values.hpp"
#include "cloudforge/registration/information.hpp"
#include "cloudforge/registration/robust_kernel.hpp"

namespace cloudforge {

// A measured relative pose between scans `from` and `to`.
struct PoseGraphEdge {
  std::size_t from = 0, to = 0;  // node indices, from != to
  // Maps points of scan `from` (its own frame) into scan `to`'s frame: the source -> target
  // transform of registering `from` (source) to `to` (target). With poses P (scan -> world) it
  // predicts P[to]^-1 * P[from].
  Eigen::Isometry3d from_to_to = Eigen::Isometry3d::Identity();
  // 6x6 information (symmetric, positive semi-definite) in estimate_information_matrix's
  // parameter order and frame (rx, ry, rz, tx, ty, tz, a motion on the left in `to`'s frame).
  Matrix6d information = Matrix6d::Identity();
  // Loop closure (an uncertain edge): robust loss, may be pruned. Odometry edges are trusted.
  bool loop_closure = false;
};

struct PoseGraph {
  std::vector<Eigen::Isometry3d> poses;  // scan -> world; the initial values
  std::vector<PoseGraphEdge> edges;
};

// An edge's misfit in metres: sqrt(e^T Information e / (trace(translation block) / 3)) with e the
// 6-vector between prediction and measurement, the RMS displacement of the edge's points when the
// information comes from estimate_information_matrix (point-to-point).
struct PoseGraphOptions {
  std::size_t max_iterations = 100;                   // Ceres iterations per solve (> 0)
  RobustKernel robust_kernel = RobustKernel::Cauchy;  // on loop-closure edges
  double robust_scale = 0.05;  // metres of misfit where the kernel starts to discount (> 0)
  // Loop closures whose misfit after the first solve exceeds this (metres) are pruned and the
  // graph solved again (Open3D's edge_prune_threshold, in metres); infinity: never prune.
  double edge_prune_threshold = 0.05;
  std::size_t reference_node = 0;  // its pose stays fixed (the gauge)
};

struct PoseGraphResult {
  std::vector<Eigen::Isometry3d> poses;   // scan -> world, optimised
  std::vector<std::size_t> kept_edges;    // edge indices used in the final solve, ascending
  std::vector<std::size_t> pruned_edges;  // loop closures pruned, ascending
  std::vector<double> edge_misfit;        // metres, per edge (pruned ones too), at the final poses
  // Ceres cost, 0.5 * sum of (robustified) squared whitened residuals: of the initial poses over
  // every edge, and of the final poses over the kept edges.
  double initial_cost = 0, final_cost = 0;
  std::size_t iterations = 0;  // Ceres iterations, every solve together
  // Nodes not linked to the reference by any kept edge keep their initial pose.
  std::vector<std::size_t> unconnected_nodes;
  bool converged = false;  // every solve reached Ceres' convergence tolerances
};

// Optimises the poses of `graph`. InvalidArgument for an empty graph, an edge naming a missing
// node or joining a node to itself, a non-rigid pose or measurement, a non-finite or non-symmetric
// information matrix, or bad options. Ceres single-threaded with a fixed ordering: the same bits
// whatever the thread count. O(iterations * (edges + nodes^1.5)) (sparse Cholesky).
PoseGraphResult optimize_pose_graph(const PoseGraph& graph, const PoseGraphOptions& options = {});

// The misfit (metres, as defined above) of `edge` under `poses`.
double pose_graph_edge_misfit(const PoseGraphEdge& edge, std::span<const Eigen::Isometry3d> poses);

}  // namespace cloudforge
