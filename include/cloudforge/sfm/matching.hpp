#pragma once
// Putative matches between two images' SIFT descriptors, and which image pairs to match.
//
// Matching is brute force: squared L2 distances between all descriptors as one float GEMM per
// block (|a|^2 + |b|^2 - 2 a.b), the two nearest neighbours of each descriptor kept, then Lowe's
// ratio test, a maximum distance and the mutual (cross) check, as COLMAP's SiftMatching.
// Distances are of the descriptors divided by 512 (so a RootSIFT descriptor has length ~1).
// Deterministic: ties go to the lower index; matches sorted by a.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "cloudforge/sfm/features.hpp"
#include "cloudforge/sfm/reconstruction.hpp"

namespace cloudforge {

struct DescriptorMatchOptions {
  double max_ratio = 0.8;  // best / second-best distance, (0, 1]: Lowe's ratio test
  // The best distance's maximum (descriptor units of 512): 0.686 is COLMAP's 0.7 rad angle.
  double max_distance = 0.686;
  bool cross_check = true;  // keep a->b only when b's nearest neighbour in a is a
};

// Matches keypoints of `a` (match.a) to keypoints of `b` (match.b), sorted by a. Either empty
// gives no matches. Throws InvalidArgument for options out of range or malformed features
// (descriptors.size() != 128 * keypoints.size()).
std::vector<KeypointMatch> match_descriptors(const SiftFeatures& a, const SiftFeatures& b,
                                             const DescriptorMatchOptions& options = {});

struct ImagePair {
  std::uint32_t a = 0, b = 0;  // image indices, a < b
  bool operator==(const ImagePair&) const = default;
};

// Every pair (a < b) of n images, sorted.
std::vector<ImagePair> exhaustive_pairs(std::size_t n);

struct PairSelectionOptions {
  // Up to this many images every pair is matched; above, each image is paired with its
  // `neighbours` most similar images by a global descriptor (retrieval).
  std::size_t exhaustive_limit = 100;
  std::size_t neighbours = 30;       // images, retrieval candidates per image, >= 1
  std::size_t vocabulary_size = 64;  // visual words (k-means centres) for the global descriptor
  std::size_t vocabulary_sample = 100000;  // descriptors sampled to train the vocabulary
  std::uint64_t seed = 1;                  // k-means seeding and sampling
};

// The pairs to match for these images' features: exhaustive for small sets, retrieval above
// exhaustive_limit; sorted, without duplicates. Deterministic for a seed.
std::vector<ImagePair> select_image_pairs(const std::vector<SiftFeatures>& features,
                                          const PairSelectionOptions& options = {});

}  // namespace cloudforge
