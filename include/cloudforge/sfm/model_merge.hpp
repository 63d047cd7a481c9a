#pragma once
// Merging sub-models reconstructed separately (one per image group) into one: each model is
// brought into the growing merged model by the similarity its shared points imply (the same
// keypoint of the same image observes a point in both), found with RANSAC on those 3D-3D pairs;
// shared images keep the merged model's pose, tracks that meet are joined. A final global bundle
// adjustment (the caller's) then removes the seams.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "cloudforge/core/transform.hpp"
#include "cloudforge/sfm/reconstruction.hpp"

namespace cloudforge {

struct ModelMergeOptions {
  // Inlier distance of a shared point, as a fraction of the merged model's median camera-to-
  // point distance (models have no metric scale of their own).
  double inlier_fraction = 0.01;
  std::size_t min_inliers = 30;  // shared points agreeing with the similarity, at least
  std::uint64_t seed = 1;        // RANSAC seed
};

struct ModelMergeResult {
  SfmReconstruction model;                      // every image index of the inputs
  std::vector<bool> merged;                     // per input model: part of `model`
  std::vector<SimilarityTransform> transforms;  // per input model: into `model`'s world
  std::vector<std::size_t> inliers;             // per input model: shared points agreeing
  std::vector<std::string> notes;               // models that could not be merged, and why
};

// The median distance from a point to the first camera that sees it (1 without points): the
// model's own length scale, for thresholds and drawing sizes.
double median_viewing_distance(const SfmReconstruction& model);

// Models must hold the same images and cameras (the mapper's models of one input do). The first
// model is the reference; the others are merged in the order of most shared points with what is
// merged so far; a model sharing too few points is left out with a note. InvalidArgument when
// the models' image or camera counts differ, or there is none.
ModelMergeResult merge_models(const std::vector<SfmReconstruction>& models,
                              const ModelMergeOptions& options = {});

}  // namespace cloudforge
