#pragma once
// Checks shared by the rasterizer and texture projection (private to rgbd/).
#include "cloudforge/core/camera.hpp"

namespace cloudforge::rgbd::detail {

// Throws InvalidArgument naming `what` unless the intrinsics have a size, valid focal lengths and
// principal point, and no distortion (rasterization is linear in the undistorted image).
void check_raster_camera(const PinholeIntrinsics& intrinsics, const char* what);

}  // namespace cloudforge::rgbd::detail
