#include "cloudforge/registration/merge_scans.hpp"

#include <algorithm>
#include <string>

#include "cloudforge/core/error.hpp"
#include "cloudforge/registration/fuse.hpp"
#include "registration/local_frame.hpp"

namespace cloudforge {
namespace {

SimilarityTransform similarity_of(const Eigen::Isometry3d& t) {
  return SimilarityTransform::from_rigid(t);
}

}  // namespace

MergedScans merge_scans(std::span<const PointCloud> given, const MergeScansOptions& o,
                        const Progress& progress) {
  if (given.size() < 2) {
    throw InvalidArgument("scans", "needs at least 2, has " + std::to_string(given.size()));
  }
  // Everything relative to the first scan's origin (survey coordinates keep float precision).
  const Eigen::Vector3d origin = given[0].origin;
  std::vector<PointCloud> local;
  for (const PointCloud& s : given) local.push_back(registration::detail::in_frame_of(s, origin));
  const std::span<const PointCloud> scans = local;
  MergedScans out;
  for (std::size_t i = 0; i < scans.size(); ++i) {
    std::size_t finite = 0;
    for (const auto& p : scans[i].points) finite += is_finite(p);
    if (finite < 3) {
      throw InvalidArgument("scans[" + std::to_string(i) + "]",
                            "has " + std::to_string(finite) + " finite points, needs at least 3");
    }
    if (o.voxel_size <= 0) {  // the coarsest scan sets it, so each keeps points at every level
      out.voxel_size = std::max(out.voxel_size, auto_voxel_size(scans[i], scans[i]));
    }
  }
  if (o.voxel_size > 0) out.voxel_size = o.voxel_size;
  const PairwiseRegistration pairwise = [&](const PointCloud& source, const PointCloud& target,
                                            const Eigen::Isometry3d& initial) {
    progress.check_cancelled();
    PairRegistrationOptions p = o.pair;
    p.voxel_size = out.voxel_size;
    p.search_rotations = false;  // see MergeOptions::pair
    if (!o.global) p.initial = similarity_of(initial);
    PairRegistration r;
    try {
      r = register_pair(source, target, p);
    } catch (const InvalidArgument&) {
      return PairwiseResult{};  // too little left at this resolution: the pair is dropped
    }
    return PairwiseResult{.transform = r.transform.rigid(),
                          .information = r.fine.information,
                          .fitness = r.fine.fitness,
                          .inlier_rmse = r.fine.inlier_rmse,
                          .ok = r.trust.trusted};
  };
  MultiwayOptions m;
  m.min_box_overlap = o.global ? 0 : m.min_box_overlap;  // unrelated frames: every pair
  m.min_fitness = o.pair.trust.min_fitness;
  m.icp.max_correspondence_distance = 2 * out.voxel_size;
  // The graph's scales follow the scans' resolution, not a fixed number of metres.
  m.graph.robust_scale = 2 * out.voxel_size;
  m.graph.edge_prune_threshold = 5 * out.voxel_size;
  // Rough frames: the scans' points are already near their place in the world.
  if (!o.global) m.initial_poses.assign(scans.size(), Eigen::Isometry3d::Identity());
  out.multiway = register_multiway(scans, m, pairwise, progress);
  out.poses = out.multiway.poses;
  out.unconnected = out.multiway.graph.unconnected_nodes;
  const double fuse = o.fuse_voxel_size > 0 ? o.fuse_voxel_size : out.voxel_size;
  out.model = fuse_scans(scans, out.poses, {.voxel_size = static_cast<float>(fuse)});
  out.model.origin = origin;
  for (auto& p : out.poses) {
    p = registration::detail::to_world(SimilarityTransform::from_rigid(p), origin).rigid();
  }
  return out;
}

}  // namespace cloudforge
