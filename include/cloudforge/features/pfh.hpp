#pragma once
// Point Feature Histograms (Rusu 2008), defined as PCL 1.13's PFHEstimation: every pair in the
// neighbourhood (the query included) binned jointly into 5 x 5 x 5 = 125 bins summing to 100.
#include <cstddef>

#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/progress.hpp"
#include "cloudforge/features/histograms.hpp"
#include "cloudforge/search/neighborhood.hpp"

namespace cloudforge {

inline constexpr std::size_t kPfhBins = 125;

struct PfhOptions {
  Neighborhood neighborhood = Neighborhood::within(0.05f);  // points around each query, it included
};

// PFH of every point: bin f1 + 5 f2 + 25 f3 of each pair (i, j), j before i in the neighbour
// order, 100 / (m (m - 1) / 2) per pair for m neighbours. Cost O(m^2) per point; parallel,
// deterministic. NaN for points without a finite position and normal. Throws as estimate_fpfh.
FeatureHistograms estimate_pfh(const PointCloud& cloud, const PfhOptions& options = {},
                               const Progress& progress = {});

// estimate_pfh, stored as the extra field "pfh" (float32, count 125). Returns the result (its
// values also kept).
FeatureHistograms add_pfh(PointCloud& cloud, const PfhOptions& options = {},
                          const Progress& progress = {});

}  // namespace cloudforge
