#pragma once
// Triangulation of 3D points from two or more posed views: linear (DLT, Hartley & Zisserman
// 12.2) on normalized coordinates, optional Gauss-Newton refinement of the reprojection error in
// pixels, and the checks incremental SfM applies (depth, triangulation angle, reprojection).
#include <cstdint>
#include <optional>
#include <span>

#include <Eigen/Core>

#include "cloudforge/core/named_values.hpp"
#include "cloudforge/sfm/reconstruction.hpp"

namespace cloudforge {

// One view of a point: its camera (not owned, must outlive the call), pose and observed pixel.
struct TriangulationView {
  const SfmCamera* camera = nullptr;
  SfmPose pose;             // world to camera
  Eigen::Vector2d pixel{};  // pixels
};

struct TriangulationOptions {
  double min_angle = 1.5;  // degrees, the largest angle between two viewing rays at least this
  double max_error = 4;    // pixels, reprojection error in every view at most this
  bool refine = true;      // Gauss-Newton on the reprojection error after the DLT
  std::size_t refine_iterations = 10;  // at most
};

enum class TriangulationStatus : std::uint8_t {
  Ok,
  Degenerate,
  BehindCamera,
  SmallAngle,
  LargeError
};
inline constexpr NamedValue<TriangulationStatus> kTriangulationStatusNames[] = {
    {TriangulationStatus::Ok, "ok"},
    {TriangulationStatus::Degenerate, "degenerate"},
    {TriangulationStatus::BehindCamera, "behind camera"},
    {TriangulationStatus::SmallAngle, "small triangulation angle"},
    {TriangulationStatus::LargeError, "large reprojection error"}};

struct TriangulatedPoint {
  TriangulationStatus status = TriangulationStatus::Degenerate;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // world
  double angle = 0;       // degrees, the largest angle between two views' rays
  double max_error = 0;   // pixels, the largest reprojection error over the views
  double mean_error = 0;  // pixels
};

// Linear triangulation from normalized coordinates (x/z, y/z) in two or more views; nullopt when
// the system is degenerate (point at infinity or fewer than two views).
std::optional<Eigen::Vector3d> triangulate_dlt(std::span<const SfmPose> poses,
                                               std::span<const Eigen::Vector2d> normalized);

// DLT (+ refinement) from pixels through each view's camera model, then the checks, in order:
// depth > 0 in every view, angle >= min_angle, error <= max_error. InvalidArgument for a null
// camera; fewer than two views give Degenerate.
TriangulatedPoint triangulate_point(std::span<const TriangulationView> views,
                                    const TriangulationOptions& options = {});

// The angle in degrees between the rays from centres c1 and c2 to point x.
double triangulation_angle(const Eigen::Vector3d& c1, const Eigen::Vector3d& c2,
                           const Eigen::Vector3d& x);

}  // namespace cloudforge
