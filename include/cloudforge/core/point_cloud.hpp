#pragma once
// The point cloud: a struct of parallel arrays (points required, everything else optional).
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "cloudforge/core/attributes.hpp"

namespace cloudforge {

struct Rgb8 {
  std::uint8_t r = 0, g = 0, b = 0;
  bool operator==(const Rgb8&) const = default;
};

struct PointCloud {
  std::vector<Eigen::Vector3f> points;   // metres by convention; NaN marks an invalid point
  std::vector<Eigen::Vector3f> normals;  // empty or points.size(); unit length or NaN
  std::vector<Rgb8> colors;              // empty or points.size(); sRGB as stored in files
  std::vector<float> intensity;          // empty or points.size(); sensor units
  AttributeMap extra;                    // other named per-point fields (e.g. curvature, alpha)
  std::uint32_t width = 0;               // row length when organized (height > 1)
  std::uint32_t height = 0;              // 1 (or 0) for an unorganized cloud
  Eigen::Isometry3f sensor_pose = Eigen::Isometry3f::Identity();  // PCD VIEWPOINT
  // Global shift: a point's true coordinates are origin + point, in double (metres). Readers set
  // it for coordinates too large for float (docs/FORMATS.md); writers add it back.
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();

  std::size_t size() const { return points.size(); }
  bool empty() const { return points.empty(); }
  bool is_organized() const { return height > 1; }
  bool has_normals() const { return !normals.empty(); }
  bool has_colors() const { return !colors.empty(); }
  bool has_intensity() const { return !intensity.empty(); }
  bool has_origin() const { return (origin.array() != 0.0).any(); }

  // Sets an unorganized layout (width = size, height = 1).
  void set_unorganized();
  // Resizes every array that is present (new points are NaN), keeping layout fields as they are.
  void resize(std::size_t n);
  // Keeps only the points at `indices`, in that order, in every array; the result is unorganized.
  PointCloud select(std::span<const std::size_t> indices) const;
  // Throws InvalidArgument when an optional array's size differs from points.size() or when
  // width * height does not match for an organized cloud.
  void validate() const;
  // Exact equality of every array (NaNs compare equal bit for bit).
  bool identical_to(const PointCloud& other) const;
};

// True when all three coordinates are finite.
inline bool is_finite(const Eigen::Vector3f& p) {
  return p.allFinite();
}

// Number of points with finite coordinates.
std::size_t count_finite(const PointCloud& cloud);

}  // namespace cloudforge
