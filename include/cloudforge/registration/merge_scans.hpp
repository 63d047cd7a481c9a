#pragma once
// Many scans to one model: every useful pair registered (without guesses, or from the scans'
// rough poses), a pose graph over them with loop closures (outliers pruned), and the scans fused
// by voxel with each point's scan index. What `cloudforge merge` and registration.multiway run.
#include <span>
#include <vector>

#include <Eigen/Geometry>

#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/progress.hpp"
#include "cloudforge/registration/multiway.hpp"
#include "cloudforge/registration/register_pair.hpp"

namespace cloudforge {

struct MergeScansOptions {
  // true: the scans' frames are unrelated, every pair is registered globally (no guess);
  // false: the scans are roughly in one frame already (a scanner's odometry) and ICP refines.
  bool global = true;
  double voxel_size = 0;       // metres, the finest registration level; 0 = from the scans
  double fuse_voxel_size = 0;  // metres, the fusion voxel; 0 = the registration voxel
  // Metric, kernel, seed, trust. Set per pair: initial, and search_rotations = false (most
  // candidate pairs do not overlap, and the multiway consensus drops wrong ones: 5x faster on
  // the 8-scan bunny test, same poses).
  PairRegistrationOptions pair;
};

struct MergedScans {
  std::vector<Eigen::Isometry3d> poses;  // scan -> world (the first scan's frame)
  PointCloud model;                      // fused, with the extra field "scan"
  MultiwayResult multiway;               // every pair tried, kept, pruned or dropped
  double voxel_size = 0;                 // metres, the registration voxel used
  // Scans no trusted pair links to the first: their poses are guesses (identity when global).
  std::vector<std::size_t> unconnected;
};

// InvalidArgument for fewer than 2 scans and the errors of the steps. Deterministic.
// O(scans^2 * pair registration) when global, O(scans * pair registration) otherwise.
MergedScans merge_scans(std::span<const PointCloud> scans, const MergeScansOptions& options = {},
                        const Progress& progress = {});

}  // namespace cloudforge
