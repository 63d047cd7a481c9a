#include "cloudforge/registration/merge_scans.hpp"

#include <algorithm>
#include <string>

#include "cloudforge/core/error.hpp"
#include "cloudforge/registration/fuse.hpp"

namespace cloudforge {
namespace {

SimilarityTransform similarity_of(const Eigen::Isometry3d& t) {
  return SimilarityTransform::from_rigid(t);
}

Eigen::Isometry3d rigid_of(const SimilarityTransform& t) {
  Eigen::Isometry3d r = Eigen::Isometry3d::Identity();
  r.linear() = t.rotation;
  r.translation() = t.translation;
  return r;
}

}  // namespace

MergedScans merge_scans(std::span<const PointCloud> scans, const MergeScansOptions& o,
                        const Progress& progress) {
  if (scans.size() < 2) {
    throw InvalidArgument("scans", "needs at least 2, has " + std::to_string(scans.size()));
  }
  MergedScans out;
  out.voxel_size = o.voxel_size > 0 ? o.voxel_size : auto_voxel_size(scans[0], scans[1]);
  std::size_t done = 0;
  const std::size_t pairs = o.global ? scans.size() * (scans.size() - 1) / 2 : scans.size();
  const PairwiseRegistration pairwise = [&](const PointCloud& source, const PointCloud& target,
                                            const Eigen::Isometry3d& initial) {
    progress.check_cancelled();
    PairRegistrationOptions p = o.pair;
    p.voxel_size = out.voxel_size;
    if (!o.global) p.initial = similarity_of(initial);
    const PairRegistration r = register_pair(source, target, p);
    ++done;
    progress.update(std::min(1.0, static_cast<double>(done) / static_cast<double>(pairs)),
                    "pair " + std::to_string(done) + (r.trust.trusted ? " trusted" : " dropped"));
    return PairwiseResult{.transform = rigid_of(r.transform),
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
  return out;
}

}  // namespace cloudforge
