#pragma once
// Normals of organized clouds (depth images) from integral images: every window sum in O(1),
// so the cost per pixel does not depend on the window size. The four methods of PCL's
// IntegralImageNormalEstimation, with depth-change (edge) detection so no window ever straddles
// an object border (windows move off an edge rather than shrink), and optionally windows that
// grow with depth.
#include <cstddef>
#include <optional>

#include <Eigen/Core>

#include "cloudforge/core/named_values.hpp"
#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/progress.hpp"
#include "cloudforge/features/normals.hpp"

namespace cloudforge {

enum class IntegralNormalMethod {
  CovarianceMatrix,    // PCA of the window (the most accurate; also gives curvature)
  Average3DGradient,   // cross product of the window's mean horizontal and vertical 3D gradients
  AverageDepthChange,  // tangents from the mean depth of windows left/right and above/below
  Simple3DGradient,    // tangents from the mean points of windows left/right and above/below
};
inline constexpr NamedValue<IntegralNormalMethod> kIntegralNormalMethodNames[] = {
    {IntegralNormalMethod::CovarianceMatrix, "covariance"},
    {IntegralNormalMethod::Average3DGradient, "average_3d_gradient"},
    {IntegralNormalMethod::AverageDepthChange, "average_depth_change"},
    {IntegralNormalMethod::Simple3DGradient, "simple_3d_gradient"}};

struct IntegralNormalOptions {
  IntegralNormalMethod method = IntegralNormalMethod::CovarianceMatrix;
  float smoothing_size = 10.0f;  // pixels: half width of the window at depth_reference
  // pixels: a pixel whose largest edge-free window is narrower (on a strip or in a corner thinner
  // than the window, or between holes) gets NaN rather than a noisy normal from a few pixels.
  float min_smoothing_size = 1.0f;
  bool depth_dependent_smoothing =
      false;                     // window half width = smoothing_size * z / depth_reference
  float depth_reference = 1.0f;  // metres; see depth_dependent_smoothing
  // unitless: 4-neighbours whose depths (z) differ by more than this times the nearer depth are
  // on two sides of an edge if the next pair out on that line differs so too (else it is noise:
  // both pixels stay out of the window sums); no window crosses an edge.
  float max_depth_change_factor = 0.02f;
  std::optional<Eigen::Vector3f> viewpoint;  // metres; normals face it; default: sensor pose
};

// Normal of every pixel of an organized cloud; depth is z in the sensor frame (cloud.sensor_pose
// maps it to the cloud's frame, as a PCD VIEWPOINT), normals come back in the cloud's frame. A
// pixel's window is a square of half width smoothing_size (or its depth-dependent size) inside the
// image holding no edge pixel (either pixel of an edge, or an invalid one): centred on the pixel
// where that fits, else moved (by as little as it takes, along an axis or a diagonal) so that it
// still holds the pixel but stays on its side of the edge, else the largest smaller such square.
// Edge pixels themselves, and pixels whose window is below min_smoothing_size, get a NaN normal
// counted as degenerate. Curvature is filled for CovarianceMatrix only (NaN for the others).
// O(pixels) whatever the window; parallel, deterministic. Throws InvalidArgument for an
// unorganized cloud or bad options; Cancelled.
NormalsResult estimate_integral_normals(const PointCloud& cloud,
                                        const IntegralNormalOptions& options = {},
                                        const Progress& progress = {});

// estimate_integral_normals, stored as add_normals stores estimate_normals: cloud.normals and the
// extra field "curvature" (float32). Returns the result, its normals moved into the cloud.
NormalsResult add_integral_normals(PointCloud& cloud, const IntegralNormalOptions& options = {},
                                   const Progress& progress = {});

}  // namespace cloudforge
