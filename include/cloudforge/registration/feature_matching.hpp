#pragma once
// Correspondences between two clouds by nearest neighbours in descriptor space (FPFH: 33-D), the
// first step of every feature-based global registration.
#include <cstdint>
#include <vector>

#include "cloudforge/features/histograms.hpp"

namespace cloudforge {

struct FeatureMatchOptions {
  // Keep only reciprocal pairs: the target's nearest source descriptor is the source point too.
  bool mutual = false;
};

struct FeatureCorrespondence {
  std::uint32_t source = 0;  // point index in the source cloud
  std::uint32_t target = 0;  // point index in the target cloud
  bool operator==(const FeatureCorrespondence&) const = default;
};

// For every source point with a finite descriptor, its nearest target descriptor (Euclidean, as
// Open3D and PCL; no ratio test), in source order. Non-finite descriptors are never matched; ties
// go to the lower target index. Parallel, deterministic. InvalidArgument when the bin counts
// differ or either side has no bins. O((n + m) log m) expected in low dimensions; kd-trees degrade
// towards brute force in 33-D but stay several times faster than it on FPFH.
std::vector<FeatureCorrespondence> match_features(const FeatureHistograms& source,
                                                  const FeatureHistograms& target,
                                                  const FeatureMatchOptions& options = {});

}  // namespace cloudforge
