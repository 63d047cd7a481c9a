#pragma once
// The rotation search behind PairRegistrationOptions::search_rotations: when ICP from one start
// ends in a wrong basin, many turned starts are screened on the coarse levels and the distinct
// basins they reach are refined and judged.
#include <cstddef>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/progress.hpp"
#include "cloudforge/registration/icp.hpp"
#include "cloudforge/registration/register_pair.hpp"

namespace cloudforge::registration::detail {

struct RotationSearch {
  std::vector<Eigen::Matrix3d> turns;  // applied to the start about the source's centroid
  std::vector<IcpLevel> levels;        // the whole pyramid; the first two screen
  IcpOptions icp;                      // metric, kernel, normals (initial and pyramid replaced)
  double radius = 0;                   // the source's bounding-box radius, for the verdict
  TrustThresholds trust;
  std::size_t refined = 5;  // distinct screened basins refined on the whole pyramid, at most
};

struct SearchOutcome {
  std::optional<IcpResult> best;  // the trusted result with the highest surface fitness, if any
  Trust trust;                    // best's verdict
  std::size_t starts = 0;         // starts screened
};

// Deterministic: starts run in order, ties go to the earlier start.
SearchOutcome search_rotations(const PointCloud& source, const PointCloud& target,
                               const SimilarityTransform& start, const RotationSearch& search,
                               const Progress& progress);

}  // namespace cloudforge::registration::detail
