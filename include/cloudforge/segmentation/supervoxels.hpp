#pragma once
// Supervoxels (VCCS, Papon et al. 2013; PCL's SupervoxelClustering): the cloud's voxels grown
// into compact patches of similar colour and orientation from seeds on a coarser grid, with
// the patches' centroids, colours, normals and which patches touch.
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/progress.hpp"
#include "cloudforge/segmentation/cluster_labels.hpp"

namespace cloudforge {

// Defaults are PCL's supervoxel tutorial's (PCL's class defaults differ only in colour, 0.1).
struct SupervoxelOptions {
  double voxel_resolution = 0.008;  // metres: edge of the voxels that are grown (finite, > 0)
  double seed_resolution = 0.1;     // metres: seed grid spacing, ~supervoxel size (>= voxel)
  double color_importance = 0.2;    // wc, weight of the colour distance (finite, >= 0)
  double spatial_importance = 0.4;  // ws, weight of the distance to the centre (finite, >= 0)
  double normal_importance = 1.0;   // wn, weight of the normal angle term (finite, >= 0)
  // Rounds of PCL's refineSupervoxels: each supervoxel restarts from the voxel nearest its
  // centroid and grows again (PCL's extract() does none; the paper iterates).
  std::size_t refinement_iterations = 0;
  // True: voxels no supervoxel reached join the adjacent supervoxel nearest by D, and
  // connected groups of voxels no seed reached become supervoxels of their own, so every
  // finite point is labelled. False: they keep label -1 (PCL's label 0).
  bool label_every_voxel = true;
};

struct Supervoxels {
  // Per point: its supervoxel or -1 (non-finite point, or unreached with label_every_voxel
  // false); per supervoxel: its points. `dropped`: seeds dropped for too few voxels around.
  Clusters clusters;
  std::vector<Eigen::Vector3f> centroids;  // per supervoxel: mean of its voxels' centroids
  std::vector<Rgb8> colors;                // per supervoxel: mean voxel colour; empty if none
  std::vector<Eigen::Vector3f> normals;    // per supervoxel: normalised sum of voxel normals
  // Pairs (a, b), a < b, ascending, once each: a voxel of a is a 26-neighbour of one of b.
  std::vector<std::pair<std::int32_t, std::int32_t>> adjacency;
  std::size_t voxel_count = 0;           // occupied voxels of voxel_resolution
  std::size_t unseeded_supervoxels = 0;  // of size(): grown from voxels no seed reached

  std::size_t size() const { return centroids.size(); }
};

// Voxelises the finite points (lattice origin 0, each voxel the mean xyz, colour and normal of
// its points; normals from the cloud when it has them, else the plane of the voxel, its
// neighbours and theirs, turned to face cloud.sensor_pose's position), seeds one supervoxel per
// occupied seed_resolution cell at the voxel nearest the cell's centre (dropped when at most
// 0.05 * pi * (seed / 2)^2 / voxel^2 voxels lie within seed / 2 of it, as PCL), then grows
// them breadth-first over the 26-neighbourhood, one level per round, int(1.8 * seed / voxel) - 1
// rounds: each supervoxel in turn takes the neighbours of its voxels that are nearer to it than
// to their owner by D = sqrt(wc Dc^2 / 255^2 + ws Ds^2 / (3 seed^2) + wn (1 - |n1.n2|)^2)
// (Dc: RGB distance over 0..255 channels; Ds: metres), then every centre is recomputed.
// Supervoxels are numbered in seed order (seed cells by ascending key), the unseeded ones
// after. No camera transform (PCL's single-camera option is not applied). Voxelisation,
// normals and seeding run in parallel, growing sequentially: the same result whatever the
// thread count. Memory about 300 bytes per voxel plus 30 per point at the peak. Throws
// InvalidArgument for bad options or an empty cloud, Cancelled on progress.cancel.
Supervoxels estimate_supervoxels(const PointCloud& cloud, const SupervoxelOptions& options = {},
                                 const Progress& progress = {});

// estimate_supervoxels, the labels stored as the int32 field "supervoxel_id". Returns it.
Supervoxels add_supervoxels(PointCloud& cloud, const SupervoxelOptions& options = {},
                            const Progress& progress = {});

}  // namespace cloudforge
