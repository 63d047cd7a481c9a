#pragma once
// Image grouping for distributed reconstruction (the design's distribution step): the view graph
// (images, weighted by verified inliers) cut into groups of at most max_group_images by METIS's
// multilevel k-way partition, then each group grown by the outside images most strongly tied to
// it, so that neighbouring groups share cameras and points to be merged by a similarity.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "cloudforge/sfm/incremental_mapper.hpp"

namespace cloudforge {

struct ImageGroupingOptions {
  std::size_t max_group_images = 50;  // images per group before the overlap is added, >= 3
  // Fraction of a group's size added from outside as overlap (at least min_overlap images).
  double overlap = 0.25;
  std::size_t min_overlap = 3;  // images, shared with the neighbours at least (a similarity
                                // from camera centres needs 3)
  std::uint64_t seed = 1;       // METIS's seed
};

// Groups of image indices (each sorted; groups ordered by their smallest image). Images in no
// verified pair form groups of their own size 1 (they cannot be reconstructed). A graph that
// fits one group gives one group. InvalidArgument for options out of range or a pair whose image
// index is >= num_images.
std::vector<std::vector<std::uint32_t>> group_images(std::size_t num_images,
                                                     std::span<const SfmVerifiedPair> pairs,
                                                     const ImageGroupingOptions& options = {});

}  // namespace cloudforge
