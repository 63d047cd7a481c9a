#pragma once
// Photographs to sparse models in one call: the folder's images and intrinsics guesses, SIFT per
// image (in parallel, as many at once as the memory budget allows), descriptor matching of the
// selected pairs, geometric verification, incremental mapping, then each point's colour from the
// photographs. Every step's time and count is reported; images that fail are named, never fatal.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "cloudforge/core/progress.hpp"
#include "cloudforge/sfm/features.hpp"
#include "cloudforge/sfm/image_groups.hpp"
#include "cloudforge/sfm/image_set.hpp"
#include "cloudforge/sfm/incremental_mapper.hpp"
#include "cloudforge/sfm/matching.hpp"
#include "cloudforge/sfm/model_merge.hpp"
#include "cloudforge/sfm/two_view.hpp"

namespace cloudforge {

struct SfmOptions {
  ImageSetOptions images;
  SiftOptions sift;
  DescriptorMatchOptions matching;
  PairSelectionOptions pairs;
  TwoViewOptions verification;
  SfmMapperOptions mapper;
  // Grouped reconstruction (the design's distribution step): the view graph cut into
  // overlapping groups, each mapped on its own (in parallel), merged by similarities, then one
  // global bundle adjustment. Off: one mapper over every image.
  bool grouped = false;
  ImageGroupingOptions grouping;
  ModelMergeOptions merge;
  std::size_t min_matches = 15;  // putative matches below this: the pair is not verified
  // Bytes the feature extraction may hold at once (SIFT's pyramids); 0 = 4 GiB. Bounds how many
  // images are extracted in parallel, never below one at a time.
  std::uint64_t memory_budget = 0;
  bool color_points = true;
  // Refine intrinsics that every image got from a K.txt (false: a given calibration is kept).
  bool refine_given_intrinsics =
      false;  // each point's colour: the mean of its observations' pixels
};

struct SfmStepSeconds {
  double features = 0, matching = 0, verification = 0, mapping = 0, coloring = 0, total = 0;
  double merging = 0;  // grouped runs: merge and final bundle adjustment (inside mapping)
};

struct SfmRunResult {
  ImageSet image_set;                 // the images read and their camera guesses
  std::vector<std::size_t> features;  // keypoints per image
  std::size_t pairs_matched = 0;      // image pairs matched
  std::size_t pairs_verified = 0;     // pairs with a usable geometry and enough inliers
  // Most registered images first; cameras and keypoints in the photographs' own pixels (as
  // COLMAP's), whatever size the features were found at.
  std::vector<SfmReconstruction> models;
  std::vector<SfmModelStats> stats;  // per model
  std::vector<SfmUnregisteredImage> unregistered;
  std::vector<std::string> notes;  // image set notes, mapper warnings, one line each
  SfmStepSeconds seconds;
  // Grouped runs: the groups (image indices) and each group's registered images before merging.
  std::vector<std::vector<std::uint32_t>> groups;
  std::vector<std::size_t> group_registered;
  std::size_t parallel_images = 1;  // images extracted at once
};

// Runs every step on `folder`. Throws what scan_image_folder throws (no images, a bad K.txt, an
// unreadable image unless skipped) and Cancelled; too few matches or a disconnected view graph
// give fewer (or no) models with the reasons in `unregistered` and `notes`.
SfmRunResult reconstruct_images(const std::string& folder, const SfmOptions& options = {},
                                const Progress& progress = {});

}  // namespace cloudforge
