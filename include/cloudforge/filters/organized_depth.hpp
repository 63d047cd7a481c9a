#pragma once
// Depth filters for organized clouds (height > 1, NaN marking pixels without depth): median and
// bilateral smoothing of depth, and hole filling that grows inward from valid pixels.
//
// Depth is z in the sensor frame (cloud.sensor_pose maps sensor to cloud coordinates; identity
// for most depth-camera clouds). Changing a point's depth moves it along its own viewing ray from
// the sensor origin (the point is scaled about the origin), so x/z and y/z, and with them its
// pixel, stay as they were. Every filter keeps the layout (width, height, one point per pixel) and
// every attribute; normals are copied as they were (re-estimate them after smoothing if they
// matter).
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "cloudforge/core/camera.hpp"
#include "cloudforge/core/point_cloud.hpp"

namespace cloudforge {

// The largest window the depth filters take (pixels): window^2 work per pixel beyond it is
// never what a user meant, and larger values would overflow pixel offsets.
inline constexpr std::size_t kMaxDepthWindow = 1001;

struct MedianDepthOptions {
  std::size_t window = 5;       // pixels, odd and >= 1: the median runs over window x window pixels
  double max_depth_change = 0;  // metres; > 0: only depths within this of the centre's take part
                                // (keeps corners and thin objects from being eaten); 0 = no limit
};

// Each valid pixel's depth replaced by the median of the valid depths in the window around it
// (the mean of the two middle ones for an even count); invalid pixels stay invalid. Throws
// InvalidArgument for an unorganized or inconsistent cloud, an even or zero window, or a negative
// or non-finite max_depth_change. O(pixels * window^2), parallel over rows, deterministic.
PointCloud median_filter_depth(const PointCloud& cloud, const MedianDepthOptions& options = {});

struct BilateralDepthOptions {
  double sigma_spatial = 2.0;  // pixels, > 0: Gaussian weight on the pixel distance
  double sigma_depth = 0.02;   // metres, > 0: Gaussian weight on the depth difference to the centre
  std::size_t window = 0;      // pixels, odd; 0 = 2 * ceil(2 * sigma_spatial) + 1
};

// Each valid pixel's depth replaced by the weighted mean of the valid depths in the window, with
// weight exp(-(du^2 + dv^2) / (2 sigma_spatial^2) - (z - z_centre)^2 / (2 sigma_depth^2)) (double
// accumulation); invalid pixels stay invalid. Throws InvalidArgument for an unorganized or
// inconsistent cloud, an even window or non-positive sigmas. O(pixels * window^2), parallel over
// rows, deterministic.
PointCloud bilateral_filter_depth(const PointCloud& cloud,
                                  const BilateralDepthOptions& options = {});

struct FillDepthHolesOptions {
  // The pixel rays of the sensor frame; unset = estimated from the valid points (see
  // estimate_pinhole_intrinsics). Distortion coefficients are not applied: the grid is taken as
  // rectified.
  std::optional<PinholeIntrinsics> intrinsics;
  std::size_t max_iterations = 0;    // growth steps inward from the valid pixels; 0 = no limit
  std::size_t max_hole_size = 1000;  // pixels; larger 4-connected holes stay empty; 0 = no limit
  // false: a pixel takes the mean depth of its valid 4-neighbours. true: each such neighbour
  // offers its inverse depth extrapolated one pixel on from the pixel beyond it (when that one is
  // valid too), which is exact on any plane but amplifies noise (sqrt(5) x).
  bool extrapolate = false;
};

struct FillDepthHolesResult {
  PointCloud cloud;                 // the input with the filled pixels made valid
  std::size_t filled = 0;           // pixels given a depth
  std::size_t holes = 0;            // 4-connected regions of invalid pixels
  std::size_t holes_too_large = 0;  // of them, larger than max_hole_size, left empty
  PinholeIntrinsics intrinsics;     // the intrinsics used (given or estimated)
  // Filled pixels, hole by hole (holes in order of their lowest pixel index), each hole in the
  // order its pixels were filled.
  std::vector<std::size_t> fill_order;
};

// Fills missing depth inward from the valid pixels around each hole (4-connected region of
// invalid pixels). Pixels with more valid 4-neighbours go first (ties: lower pixel index; a pixel
// filled earlier counts as valid for the later ones), each taking the mean depth of its valid
// 4-neighbours (see `extrapolate`). A filled pixel's step is one more than the lowest step among
// those neighbours (valid pixels are step 0); none is filled beyond max_iterations steps. The new
// point lies on its pixel's ray at that depth; its other attributes (colour, normal, intensity,
// extra fields) are copied from the neighbour whose depth is nearest the new one (ties: lower
// pixel index). The plain mean is exact on surfaces of constant depth; on a slanted surface a
// pixel filled from one side lags by about half its depth change per pixel, and the lag adds up
// towards a hole's middle (extrapolate removes it on planes). Throws InvalidArgument for an
// unorganized or inconsistent cloud, intrinsics whose size differs from the cloud's or whose focal
// lengths are not positive, or intrinsics that cannot be estimated (only needed when a hole is to
// be filled). O(pixels + hole pixels * log), holes filled in parallel, deterministic.
FillDepthHolesResult fill_depth_holes(const PointCloud& cloud,
                                      const FillDepthHolesOptions& options = {});

// Pinhole intrinsics fitted to an organized cloud: with (x, y, z) a valid point in the sensor frame
// at pixel (u = column, v = row), least squares on u = fx * x/z + cx and v = fy * y/z + cy (two
// independent straight-line fits, double accumulation in a fixed order). width and height are the
// cloud's; distortion is zero. Throws InvalidArgument for an unorganized cloud or when the fit is
// degenerate (fewer than two distinct x/z or y/z values, or a non-positive focal length).
PinholeIntrinsics estimate_pinhole_intrinsics(const PointCloud& cloud);

}  // namespace cloudforge
