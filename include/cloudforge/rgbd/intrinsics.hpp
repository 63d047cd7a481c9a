#pragma once
// Depth-camera calibration files: PCL's grabber XML (`<rgb>` and `<depth>` sections with
// focal_length_x/y, principal_point_x/y and, for depth, z_multiplication_factor) and Open3D's
// camera intrinsic JSON ({"width", "height", "intrinsic_matrix": 9 numbers, column-major}).
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include <Eigen/Geometry>

#include "cloudforge/core/camera.hpp"

namespace cloudforge {

// The largest RGB-D frame (depth or colour) read: 2^25 pixels (8192 x 4096, four times an 8K
// depth camera's). A frame is a cloud of that many points (~1 GB at the limit), and larger
// "frames" are mistakes or attacks; io/image's general ceiling (2^28) is for textures.
inline constexpr std::uint64_t kMaxFramePixels = std::uint64_t{1} << 25;

struct RgbdCalibration {
  PinholeIntrinsics depth;                  // the depth camera (the only one in Open3D's JSON)
  std::optional<PinholeIntrinsics> colour;  // the colour camera, when the file has one
  std::optional<double> depth_scale;        // metres per depth unit, when the file gives it
};

struct CalibrationReadOptions {
  // The image size in pixels, 0 = unknown. A file without a size (the XML) takes it; a file with
  // one (the JSON) must agree. Applies to both cameras.
  std::uint32_t width = 0, height = 0;
};

// Reads either format (told apart by the first character, '<' or '{') and validates it: focal
// lengths finite and > 0, principal point finite and inside the image (0 <= cx < width, 0 <= cy
// < height; >= 0 when the size is unknown), depth scale finite and > 0, the JSON's matrix a
// pinhole K (no skew, last row 0 0 1). Throws IoError naming the file, the line (XML) and the
// field.
RgbdCalibration read_rgbd_calibration(const std::string& path,
                                      const CalibrationReadOptions& options = {});
// The same from text in memory; `name` is used in error messages.
RgbdCalibration parse_rgbd_calibration(std::string_view text, std::string_view name,
                                       const CalibrationReadOptions& options = {});

// Throws InvalidArgument naming `what` (e.g. "intrinsics") unless the focal lengths are finite
// and > 0 and the principal point is finite and inside a width x height image; width or height 0
// checks against the intrinsics' own size, and when both are known they must be equal.
void check_intrinsics(const PinholeIntrinsics& intrinsics, std::uint32_t width,
                      std::uint32_t height, std::string_view what);

// Throws InvalidArgument naming `what` when the intrinsics have distortion coefficients: depth
// images, z-buffers and projections here are pinhole (undistort the images first).
void check_undistorted(const PinholeIntrinsics& intrinsics, std::string_view what);

// Throws InvalidArgument naming `what` unless `pose` is rigid as core/transform.hpp's not_rigid
// defines it (the tolerance of every pose a user gives).
void check_rigid_pose(const Eigen::Isometry3d& pose, std::string_view what);

}  // namespace cloudforge
