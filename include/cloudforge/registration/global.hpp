#pragma once
// Global registration: aligning two clouds without an initial guess from FPFH correspondences,
// by RANSAC with pre-rejection (PCL's SampleConsensusPrerejective, Open3D's checkers) or by Fast
// Global Registration (Zhou, Park and Koltun, ECCV 2016). Both are deterministic for a seed on
// every thread count. The result is a starting point for fine registration (estimate_icp).
#include <cstddef>
#include <cstdint>

#include "cloudforge/core/named_values.hpp"
#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/progress.hpp"
#include "cloudforge/core/transform.hpp"
#include "cloudforge/features/histograms.hpp"
#include "cloudforge/features/normals.hpp"

namespace cloudforge {

struct RansacOptions {
  double max_correspondence_distance = 0.015;  // metres; inlier distance (finite, > 0)
  // [0, 1): a sample whose triangle edges differ in length between the clouds by a ratio below
  // this is rejected before any transform is estimated (PCL's similarity threshold); 0 = off.
  double edge_similarity = 0.9;
  // Degrees, [0, 180); 0 = off. A sample whose rotated source normals differ from the target's by
  // more is rejected (needs normals in both clouds).
  double max_normal_angle_deg = 0;
  bool mutual = false;                  // reciprocal feature matches only (match_features)
  std::size_t max_iterations = 100000;  // samples drawn at most (> 0)
  // (0, 1): stop once a sample of 3 inlier matches would have been drawn with this probability,
  // given the best hypothesis's fraction of inlier matches.
  double confidence = 0.999;
  std::uint64_t seed = 1;  // the same seed gives the same result, whatever the thread count
  // The best sample is refitted on its inliers until they stop changing: point-to-point ICP at
  // max_correspondence_distance, then at half of it, each this many steps at most (0 = the
  // sample's transform as drawn).
  std::size_t refine_iterations = 30;
};

struct FgrOptions {
  double max_correspondence_distance = 0.015;  // metres; final robust scale, and inlier distance
  std::size_t iterations = 64;                 // Gauss-Newton steps (> 0)
  double division_factor = 1.4;   // > 1: the robust scale shrinks by this every 4 steps
  double tuple_scale = 0.95;      // (0, 1): edge-length ratio a tuple of 3 matches must keep
  std::size_t max_tuples = 1000;  // tuples kept at most by the tuple test (> 0)
  // Reciprocal matches only (the paper's first test). Off by default: on partial bunny views it
  // kept 10 right matches of 108, where forward matches had 80 of 1000 and the tuple test alone
  // pruned them well enough.
  bool mutual = false;
  std::uint64_t seed = 1;  // the tuple test's draws
  // Point-to-point ICP steps polishing the optimum, as RansacOptions::refine_iterations (0 = off:
  // the paper's result, whose accuracy is bounded by the few matches that survive the tests).
  std::size_t refine_iterations = 30;
};

struct GlobalResult {
  SimilarityTransform transform;  // source -> target, rigid (scale 1)
  double fitness = 0;       // source points with a target point within the distance / finite ones
  double inlier_rmse = 0;   // metres, RMS distance of those pairs
  std::size_t inliers = 0;  // source points with a target point within the distance
  std::size_t correspondences = 0;  // feature matches the search used
  std::size_t iterations = 0;       // RANSAC samples drawn / FGR steps taken
  // false: no hypothesis passed the checks (RANSAC) or too few matches survived the tests (FGR);
  // the transform is then the identity and must not be used.
  bool valid = false;
};

// RANSAC over FPFH matches (source_features[i] describes source.points[i]): draws 3 matches per
// iteration, rejects them by edge-length similarity and optional normal angle and when a sampled
// pair lands farther apart than the distance, estimates the rigid transform (Umeyama) and scores
// it by the inlier count over every finite source point (kd-tree), ties by lower RMSE then lower
// iteration. The best is refitted on its inliers (refine_iterations). Iterations run in fixed
// rounds, each drawing from its own seed(seed, iteration), so the thread count never changes the
// result. InvalidArgument for bad options, clouds without 3 finite points, descriptors whose count
// differs from the cloud's point count, fewer than 3 matches, or missing normals for the normal
// check. O(iterations + evaluated * n log m).
GlobalResult estimate_ransac_prerejective(const PointCloud& source, const PointCloud& target,
                                          const FeatureHistograms& source_features,
                                          const FeatureHistograms& target_features,
                                          const RansacOptions& options = {},
                                          const Progress& progress = {});

// Fast Global Registration: feature matches (reciprocal when mutual) filtered by the tuple test,
// then Gauss-Newton steps on a 6-vector twist minimising the Geman-McClure loss of the matched
// distances, its scale shrinking from the clouds' diameter to max_correspondence_distance
// (graduated non-convexity). In double; deterministic. Polished by ICP (refine_iterations) and
// scored as RANSAC. Same errors. O(m log m + iterations * matches).
GlobalResult estimate_fgr(const PointCloud& source, const PointCloud& target,
                          const FeatureHistograms& source_features,
                          const FeatureHistograms& target_features, const FgrOptions& options = {},
                          const Progress& progress = {});

enum class GlobalMethod { Ransac, Fgr };
inline constexpr NamedValue<GlobalMethod> kGlobalMethodNames[] = {{GlobalMethod::Ransac, "ransac"},
                                                                  {GlobalMethod::Fgr, "fgr"}};

struct GlobalOptions {
  GlobalMethod method = GlobalMethod::Ransac;
  // Metres; both clouds are voxel-downsampled (centroids) at this size first. 0 = the larger of
  // the two clouds' bounding-box diagonals / 40.
  double voxel_size = 0;
  double normal_radius = 2;   // voxels; normals from the neighbours within (at most 30)
  double feature_radius = 5;  // voxels; FPFH from the neighbours within (at most 100)
  double max_distance = 1.5;  // voxels; inlier distance of the search and of the score
  // How the normals are oriented (toward each cloud's sensor_pose by default, as scans are).
  NormalOrientation orient = NormalOrientation::TowardViewpoint;
  // The search's options; their max_correspondence_distance is replaced by max_distance voxels.
  RansacOptions ransac;
  FgrOptions fgr;
};

// One call: downsample both clouds, estimate normals and FPFH, run the chosen search. The result's
// fitness and RMSE are those of the downsampled source. InvalidArgument for bad options and the
// errors of the steps. Progress is checked between steps.
GlobalResult register_global(const PointCloud& source, const PointCloud& target,
                             const GlobalOptions& options = {}, const Progress& progress = {});

}  // namespace cloudforge
