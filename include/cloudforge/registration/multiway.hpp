#pragma once
// Many scans into one frame: pairwise registration over candidate pairs (consecutive scans, and
// pairs whose boxes overlap under the initial poses), a pose graph over every scan with the
// non-consecutive pairs as loop closures, optimised with robust edges and pruned outliers.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include <Eigen/Geometry>

#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/progress.hpp"
#include "cloudforge/registration/icp.hpp"
#include "cloudforge/registration/information.hpp"
#include "cloudforge/registration/pose_graph.hpp"

namespace cloudforge {

struct PairwiseResult {
  Eigen::Isometry3d transform = Eigen::Isometry3d::Identity();  // source -> target
  Matrix6d information = Matrix6d::Zero();  // as estimate_information_matrix (target frame)
  double fitness = 0;                       // inlier fraction of the source, [0, 1]
  double inlier_rmse = 0;                   // metres
  bool ok = false;                          // false: no usable result (the pair is dropped)
};

// One pairwise registration: (source, target, initial source -> target guess) -> result. Called
// in a fixed order, one pair at a time.
using PairwiseRegistration = std::function<PairwiseResult(
    const PointCloud& source, const PointCloud& target, const Eigen::Isometry3d& initial)>;

struct MultiwayOptions {
  // scan -> world guesses, one per scan; empty: the frames are unrelated, and the poses come
  // from the registered pairs along a maximum spanning tree by fitness (its edges trusted,
  // every other pair a loop closure the graph may prune; closures farther than 4 times
  // graph.edge_prune_threshold from the tree's poses are dropped before the solve).
  std::vector<Eigen::Isometry3d> initial_poses;
  // Non-consecutive pairs are tried when their world boxes (under the initial poses, grown by
  // icp.max_correspondence_distance) share at least this fraction of the smaller box's volume.
  double min_box_overlap = 0.3;
  double min_fitness = 0.3;  // pairs registered with a lower fitness are dropped, [0, 1]
  // The default pairwise step: estimate_icp with these options (`initial` replaced per pair),
  // then the point-to-point information at its max_correspondence_distance.
  IcpOptions icp;
  PoseGraphOptions graph;  // graph.reference_node keeps its initial pose
};

enum class MultiwayEdgeStatus : std::uint8_t {
  Kept,     // in the final pose graph
  Pruned,   // a loop closure the pose graph pruned (or that disagreed with the spanning tree)
  Dropped,  // the pairwise step failed or its fitness was below min_fitness
};

struct MultiwayEdge {
  std::size_t from = 0, to = 0;  // from (source) -> to (target), from < to
  bool loop_closure = false;     // false for consecutive scans (odometry)
  PairwiseResult pairwise;
  MultiwayEdgeStatus status = MultiwayEdgeStatus::Dropped;
};

struct MultiwayResult {
  std::vector<Eigen::Isometry3d> poses;  // scan -> world
  std::vector<MultiwayEdge> edges;       // every candidate pair, in the order they were tried
  PoseGraphResult graph;                 // its edge indices count the non-dropped edges, in order
};

// ICP then information, as MultiwayOptions describes; the default `pairwise`.
PairwiseRegistration icp_pairwise(const IcpOptions& icp);

// Registers `scans` (each in its own frame) to one world frame. An empty `pairwise` uses
// icp_pairwise(options.icp). InvalidArgument for fewer than 2 scans, initial poses of the wrong
// count or not rigid, or bad options. Deterministic when `pairwise` is (the default is, whatever
// the thread count). O(pairs * pairwise + graph).
MultiwayResult register_multiway(std::span<const PointCloud> scans,
                                 const MultiwayOptions& options = {},
                                 const PairwiseRegistration& pairwise = {},
                                 const Progress& progress = {});

}  // namespace cloudforge
