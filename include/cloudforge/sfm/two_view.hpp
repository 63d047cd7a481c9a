#pragma once
// Geometric verification of one image pair (COLMAP's two-view geometry): essential matrix on
// undistorted points (known intrinsics), fundamental matrix and homography, each by seeded
// LO-RANSAC; the configuration is decided from their inlier counts, and the relative pose
// recovered from the essential matrix (cheirality test on triangulated inliers).
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "cloudforge/core/named_values.hpp"
#include "cloudforge/sfm/reconstruction.hpp"

namespace cloudforge {

enum class TwoViewConfig : std::uint8_t {
  Degenerate,    // too few inliers for any model: no usable geometry
  Calibrated,    // essential matrix explains the matches (intrinsics trusted)
  Uncalibrated,  // only the fundamental matrix does (intrinsics doubtful); pose from K^T F K
  Planar,        // homography explains most matches, with parallax: a planar scene
  Panoramic,     // homography explains most matches, no parallax: pure rotation, no baseline
};
inline constexpr NamedValue<TwoViewConfig> kTwoViewConfigNames[] = {
    {TwoViewConfig::Degenerate, "degenerate"},
    {TwoViewConfig::Calibrated, "calibrated"},
    {TwoViewConfig::Uncalibrated, "uncalibrated"},
    {TwoViewConfig::Planar, "planar"},
    {TwoViewConfig::Panoramic, "panoramic"}};

struct TwoViewOptions {
  double max_error = 4;       // pixels at a 3072-pixel image side; scaled by max(w, h) / 3072
  double confidence = 0.999;  // RANSAC's probability of drawing an all-inlier sample, (0, 1)
  std::size_t max_iterations = 10000;  // RANSAC draws at most, per model
  std::size_t min_num_inliers = 15;    // matches; fewer inliers for every model: Degenerate
  double min_e_f_inlier_ratio = 0.95;  // E inliers / F inliers at least this: Calibrated
  double max_h_inlier_ratio = 0.8;     // H inliers / E (or F) inliers above this: Planar/Panoramic
  double min_panoramic_angle = 1.0;    // degrees; median triangulation angle below it: Panoramic
  std::uint64_t seed = 0;              // RANSAC seed; the same seed gives the same result
};

struct TwoViewGeometry {
  TwoViewConfig config = TwoViewConfig::Degenerate;
  // The inlier matches of the model that decided the configuration (E, F or H), in input order.
  std::vector<KeypointMatch> inliers;
  // b relative to a: x_b = R x_a + t (a's camera frame as the world), |t| = 1. Valid when
  // has_pose (Calibrated, Uncalibrated, Planar; for Panoramic t is meaningless and has_pose false).
  SfmPose relative_pose;
  bool has_pose = false;
  double triangulation_angle = 0;  // degrees, median over the inliers in front of both cameras
  std::size_t num_inliers_e = 0, num_inliers_f = 0, num_inliers_h = 0;  // per model
  Eigen::Matrix3d essential = Eigen::Matrix3d::Zero();    // normalized coordinates, b^T E a = 0
  Eigen::Matrix3d fundamental = Eigen::Matrix3d::Zero();  // pixels, b^T F a = 0
  Eigen::Matrix3d homography = Eigen::Matrix3d::Zero();   // pixels, b ~ H a
};

// Verifies the putative `matches` (indices into points_a / points_b, pixels) between two images
// with cameras a and b. Deterministic for a seed. InvalidArgument for an invalid camera, a match
// index out of range or options out of range; fewer than min_num_inliers matches give Degenerate.
TwoViewGeometry verify_two_view(const SfmCamera& a, std::span<const Eigen::Vector2d> points_a,
                                const SfmCamera& b, std::span<const Eigen::Vector2d> points_b,
                                std::span<const KeypointMatch> matches,
                                const TwoViewOptions& options = {});

// The RANSAC threshold in pixels for an image of this size: max_error * max(w, h) / 3072.
double scaled_max_error(double max_error, std::uint32_t width, std::uint32_t height);

}  // namespace cloudforge
