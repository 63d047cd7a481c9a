#pragma once
// Fast Point Feature Histograms (Rusu 2009), defined exactly as PCL 1.13's FPFHEstimation so
// descriptors are interchangeable: 3 sub-histograms of 11 bins (f1 angle, f2, f3), each summing
// to 100.
#include <cstddef>

#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/progress.hpp"
#include "cloudforge/features/histograms.hpp"
#include "cloudforge/search/neighborhood.hpp"

namespace cloudforge {

inline constexpr std::size_t kFpfhBins = 33;

struct FpfhOptions {
  // Points around each query, the query included (PCL uses a radius; about 2.5 - 5x the spacing,
  // and larger than the radius the normals were estimated with).
  Neighborhood neighborhood = Neighborhood::within(0.05f);
};

// FPFH of every point. As PCL: SPFH(p) bins the pair features of p with each neighbour q != p,
// 100 / (neighbours - 1) per pair; FPFH(p) = sum over neighbours q at non-zero distance of
// SPFH(q) / |p - q|^2 (squared distance, as PCL), each sub-histogram rescaled to sum 100; p's own
// SPFH is not added. Neighbours with NaN normals are skipped (PCL would bin garbage). A point
// without a finite position and normal gets NaN. Parallel, deterministic; two passes over the
// neighbourhoods, whose lists are kept between them while they take at most 512 MB (8 bytes per
// neighbour; beyond that the second pass searches again); 2 x 33 floats per point. Throws
// InvalidArgument when the cloud has no normals or the neighbourhood is invalid; Cancelled.
FeatureHistograms estimate_fpfh(const PointCloud& cloud, const FpfhOptions& options = {},
                                const Progress& progress = {});

// estimate_fpfh, stored as the extra field "fpfh" (float32, count 33). Returns the result (its
// values also kept).
FeatureHistograms add_fpfh(PointCloud& cloud, const FpfhOptions& options = {},
                           const Progress& progress = {});

}  // namespace cloudforge
