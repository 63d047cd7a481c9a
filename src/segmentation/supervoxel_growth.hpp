#pragma once
// Growing supervoxels over the voxel graph: the flow-constrained expansion of VCCS, the centres'
// updates, PCL's reseeding for refinement, and the fill of voxels no seed reached.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "cloudforge/core/progress.hpp"
#include "cloudforge/search/kdtree.hpp"
#include "segmentation/supervoxel_graph.hpp"

namespace cloudforge::segmentation::detail {

// The weights of D^2, normalisation folded in: color = wc / 255^2, spatial = ws / (3 seed^2),
// normal = wn.
struct SupervoxelWeights {
  float color = 0, spatial = 0, normal = 0;
};

// D between a supervoxel centre and a voxel.
float supervoxel_distance(const VoxelFeature& centre, const VoxelFeature& voxel,
                          const SupervoxelWeights& w);

struct Growth {
  std::vector<std::int32_t> owner;     // per voxel: its supervoxel, or -1
  std::vector<float> distance;         // per voxel: D to its owner's centre when it was taken
  std::vector<VoxelFeature> centres;   // per supervoxel
  std::vector<std::uint8_t> alive;     // per supervoxel: 0 once it lost every voxel
  std::vector<std::uint32_t> claimed;  // per voxel: the round it was last taken in (+1)
};

// A growth with one supervoxel per seed voxel (distance 0, centre = that voxel).
Growth plant_seeds(const VoxelGraph& g, const std::vector<std::uint32_t>& seeds);

// Up to `rounds` rounds of expansion, centres recomputed after each; stops early once a round
// takes no voxel (the next ones would take none either).
void expand(const VoxelGraph& g, const SupervoxelWeights& w, std::size_t rounds, Growth& growth,
            const Progress& progress);

// Each centre the mean of its voxels (normal: the normalised sum); empty supervoxels die.
void update_centres(const VoxelGraph& g, Growth& growth);

// PCL's reseed: every voxel freed, each live supervoxel restarted at the voxel nearest its
// centre (the centre kept); one whose voxel an earlier supervoxel took dies.
void reseed(const VoxelGraph& g, const KdTree& voxel_tree, Growth& growth);

// Unowned voxels next to owned ones join the adjacent supervoxel nearest by D (ties: the lower
// one), repeated until none is left that touches one; each remaining connected group of
// unowned voxels becomes a new supervoxel. Returns how many were made.
std::size_t fill_unreached(const VoxelGraph& g, const SupervoxelWeights& w, Growth& growth);

}  // namespace cloudforge::segmentation::detail
