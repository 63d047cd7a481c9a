#pragma once
// Depth (+ colour) images to organized clouds and back.
//
// Pixel (u = column, v = row) with depth z (metres) becomes the point
// ((u - cx) * z / fx, (v - cy) * z / fy, z) in the depth camera's frame: pixel centres at
// integer coordinates, as PCL's grabbers and Open3D do. The arithmetic is float, in the order of
// PCL's image grabber (z = d * scale; x = (u - cx) * z * (1 / fx)), so its clouds are reproduced
// bit for bit.
#include <cstdint>
#include <optional>

#include <Eigen/Core>

#include "cloudforge/core/camera.hpp"
#include "cloudforge/core/image.hpp"
#include "cloudforge/core/point_cloud.hpp"

namespace cloudforge {

struct RgbdOptions {
  // Metres per depth unit, finite and > 0; unset: 0.001 for a 16-bit image (millimetres), 1 for
  // a float image (metres).
  std::optional<double> depth_scale;
  double max_depth = 0;  // metres, >= 0: deeper pixels are invalid (NaN); 0 = no limit
  // The colour camera when it is not the depth camera: its intrinsics (their size must be the
  // colour image's) and the rigid 4x4 taking depth-camera points into its frame (unset: the
  // identity, for co-located sensors with different resolutions). Each valid point takes the
  // colour of the nearest pixel it projects to (no occlusion test); points projecting outside
  // the colour image, behind it, or invalid ones are black. Without either, colour is sampled at
  // the depth pixel itself, which needs the two images to have the same size (invalid points
  // keep their pixel's colour, as PCL's clouds do).
  std::optional<PinholeIntrinsics> colour_intrinsics;
  std::optional<Eigen::Matrix4d> depth_to_colour;
};

// The organized cloud (width x height of the depth image, one point per pixel, NaN where the
// depth is 0, negative, non-finite or beyond max_depth), coloured when `colour` is given. Depth:
// one channel, uint16 or float32. Colour: 8-bit grey, RGB or RGBA (alpha dropped), or 16-bit
// (scaled to 8). Throws InvalidArgument for another image type, an empty image, intrinsics
// whose size differs from the depth image's (width/height 0: taken from it) or that are invalid
// (check_intrinsics) or distorted, colour and depth of different sizes without colour
// intrinsics, a depth_to_colour that is not rigid, or options out of range. Parallel over rows,
// deterministic.
PointCloud rgbd_to_cloud(const Image& depth, const Image* colour,
                         const PinholeIntrinsics& intrinsics, const RgbdOptions& options = {});

struct DepthImageOptions {
  PixelType type = PixelType::UInt16;  // UInt16 (units of depth_scale) or Float32
  // Metres per unit, finite and > 0; unset: 0.001 for UInt16 (millimetres), 1 for Float32.
  std::optional<double> depth_scale;
};

// The depth image of an organized cloud: each pixel the z of its point in the sensor frame
// (cloud.sensor_pose undone) divided by depth_scale, rounded to the nearest unit for UInt16. 0
// marks an invalid pixel: a NaN point, z <= 0, or (UInt16) a depth beyond 65535 units. Throws
// InvalidArgument for an unorganized or inconsistent cloud or options out of range. Parallel
// over rows, deterministic. rgbd_to_cloud of the result with the same scale gives the depths
// back within float rounding.
Image cloud_to_depth_image(const PointCloud& cloud, const DepthImageOptions& options = {});

}  // namespace cloudforge
