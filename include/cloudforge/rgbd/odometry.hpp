#pragma once
// Frame-to-frame RGB-D odometry (KinectFusion's projective ICP, with Steinbrücker / Kerl's
// photometric term as Open3D's hybrid Jacobian): the rigid motion taking a source frame's camera
// into a target frame's camera, by Gauss-Newton on a coarse-to-fine pyramid.
//
// Correspondences are projective: each valid source pixel's point, moved by the current estimate
// into the target camera, projects to the target pixel it lands on (nearest); the pair is kept
// when that pixel is valid, the points are closer than max_distance and their normals agree
// within max_normal_angle_deg. Each pair contributes the point-to-plane residual
// n_t . (T p_s - p_t) and, with photometric_weight > 0, the intensity residual
// I_t(project(T p_s)) - I_s(p_s) (bilinear in the target, its gradient from Sobel filters).
//
// The target is any organized frame in its own camera's frame: a depth image (make_rgbd_frame)
// or a ray-cast of a model (rgbd_frame_from_cloud, e.g. with the TSDF's normals).
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "cloudforge/core/camera.hpp"
#include "cloudforge/core/image.hpp"
#include "cloudforge/core/point_cloud.hpp"

namespace cloudforge {

// One organized frame: depth along the camera's z per pixel (metres, NaN = invalid), optional
// intensity in [0, 1] and optional unit normals (camera frame, facing the camera; NaN =
// invalid). Pixel (u, v) is index v * width + u, its point ((u - cx) z / fx, (v - cy) z / fy, z).
struct RgbdFrame {
  PinholeIntrinsics intrinsics;          // width x height, no distortion
  std::vector<float> depth;              // metres, width * height
  std::vector<float> intensity;          // empty (geometry only) or width * height
  std::vector<Eigen::Vector3f> normals;  // empty (estimated per level) or width * height
};

struct RgbdFrameOptions {
  // Metres per depth unit, finite and > 0; unset: 0.001 for a 16-bit image, 1 for a float one.
  std::optional<double> depth_scale;
  double min_depth = 0;  // metres, >= 0: nearer pixels are invalid
  double max_depth = 4;  // metres, > min_depth: deeper pixels are invalid (Open3D's default)
};

// A frame from a depth image (one channel, uint16 or float32, 0 / non-finite = invalid) and an
// optional colour image of the same size (8- or 16-bit grey, RGB or RGBA), whose intensity is
// (0.299 R + 0.587 G + 0.114 B) / full scale. Throws InvalidArgument naming "depth", "colour",
// "intrinsics" (check_intrinsics against the depth size; distortion refused) or the option.
RgbdFrame make_rgbd_frame(const Image& depth, const Image* colour,
                          const PinholeIntrinsics& intrinsics,
                          const RgbdFrameOptions& options = {});
// A frame from an organized cloud in the camera's frame (cloud.sensor_pose is undone first), as
// a ray-cast gives: depth = each point's z (NaN points and z <= 0 invalid; a point off its
// pixel's ray is taken at its z), normals when the cloud has them, intensity from `intensity`
// or else from `colors`. Throws InvalidArgument for an unorganized cloud or a size that differs
// from the intrinsics'.
RgbdFrame rgbd_frame_from_cloud(const PointCloud& cloud, const PinholeIntrinsics& intrinsics);

// One pyramid level: the frame at this resolution and what the solver reads from it.
struct RgbdPyramidLevel {
  PinholeIntrinsics intrinsics;
  std::vector<Eigen::Vector3f> points;        // camera frame, NaN = invalid
  std::vector<Eigen::Vector3f> normals;       // unit, facing the camera, NaN = invalid
  std::vector<float> intensity;               // empty or one per pixel
  std::vector<float> gradient_u, gradient_v;  // intensity per pixel along u and v (Sobel / 8)
};

struct RgbdPyramidOptions {
  std::size_t levels = 3;  // >= 1; level 0 is the frame itself, each next one half its size
  // Metres: a coarse pixel averages the valid fine depths of its 2 x 2 block within this of the
  // nearest one (so foreground and background never blend), also the largest depth step
  // between neighbours that a normal is estimated across (scaled by depth / 1 m).
  double depth_tolerance = 0.03;
};

struct RgbdPyramid {
  std::vector<RgbdPyramidLevel> levels;  // finest first
  std::size_t valid_pixels() const;      // valid points at level 0
};

// Coarse-to-fine pyramid: depth 2 x 2 averaged (tolerance above), intrinsics halved about pixel
// centres (f / 2, (c - 0.5) / 2), intensity 2 x 2 box-averaged, normals from central differences
// of the points (NaN where a neighbour is invalid or the depth jumps) unless the frame has them
// (level 0; coarser levels average them). A level smaller than 8 x 8 pixels is not made. Throws
// InvalidArgument for an inconsistent frame. Parallel over rows, deterministic. O(pixels).
RgbdPyramid make_rgbd_pyramid(const RgbdFrame& frame, const RgbdPyramidOptions& options = {});

// The kernel weighting each residual (iteratively reweighted least squares).
enum class OdometryKernel { None, Huber, Tukey };

// Why a frame could not be tracked; the caller must not fuse it.
enum class TrackingStatus {
  Tracked,
  NoValidDepth,           // the source or target has no valid pixel
  TooFewCorrespondences,  // fewer than min_correspondences pairs at the finest level
  LowFitness,             // pairs / valid source pixels below min_fitness
  Degenerate,             // the geometry (and texture) leaves a motion unconstrained
  ExcessiveMotion,        // the result moves farther than max_translation / max_rotation_deg
};

struct OdometryOptions {
  Eigen::Isometry3d initial = Eigen::Isometry3d::Identity();  // source -> target guess; rigid
  // Most Gauss-Newton iterations per pyramid level, coarsest first (as Open3D's {20, 10, 5});
  // its size is the number of levels used, each >= 1. A level stops early below min_step.
  std::vector<std::size_t> iterations = {10, 10, 8};
  double max_distance = 0.07;        // metres, > 0: farther pairs are rejected (at level 0;
                                     // doubled per coarser level)
  double max_normal_angle_deg = 30;  // degrees in (0, 180]; 180 = no normal test
  double photometric_weight = 0;     // >= 0: weight of the intensity term; 0 = geometry only
  OdometryKernel kernel = OdometryKernel::None;
  double geometric_kernel_scale = 0.01;   // metres, > 0 (Huber / Tukey)
  double photometric_kernel_scale = 0.1;  // intensity units, > 0 (Huber / Tukey)
  // A level is done when a step moves by less than this (|rotation| radians times 1 m plus
  // |translation| metres, >= 0): 20 um, well below a depth camera's noise.
  double min_step = 2e-5;
  // Lost-track verdict:
  std::size_t min_correspondences = 1000;
  double min_fitness = 0.3;  // in [0, 1]
  // Smallest / largest eigenvalue of the final normal equations (rotations scaled by the mean
  // depth, so both are metres) below this: degenerate.
  double min_condition = 1e-6;
  double max_translation = 0.5;  // metres, > 0
  double max_rotation_deg = 45;  // degrees, > 0
};

struct OdometryResult {
  Eigen::Isometry3d transform = Eigen::Isometry3d::Identity();  // source -> target camera
  TrackingStatus status = TrackingStatus::NoValidDepth;
  std::string reason;               // empty when tracked, else why not, with the numbers
  bool converged = false;           // the finest level's last step was below min_step
  std::size_t correspondences = 0;  // at the finest level, at the result
  double fitness = 0;               // correspondences / valid source pixels (finest level)
  double rmse = 0;                  // metres, RMS point-to-plane residual of the pairs
  double photometric_rmse = 0;      // RMS intensity residual of the pairs (0 without intensity)
  double condition = 0;             // smallest / largest eigenvalue (see min_condition)
  std::size_t iterations = 0;       // over all levels
  // The final normal equations J^T W J (rotation first, then translation, as the step): the
  // information of this edge in a pose graph.
  Eigen::Matrix<double, 6, 6> information = Eigen::Matrix<double, 6, 6>::Zero();

  bool tracked() const { return status == TrackingStatus::Tracked; }
};

// Source -> target camera motion. The pyramids need at least options.iterations.size() levels;
// photometric_weight > 0 needs intensity in both. The result is flagged (status, reason), never
// thrown, when tracking fails; InvalidArgument for bad options (named) or pyramids ("source",
// "target"). The same bits whatever the thread count (per-row partial sums added in row order).
// O(pixels * iterations).
[[nodiscard]] OdometryResult estimate_rgbd_odometry(const RgbdPyramid& source,
                                                    const RgbdPyramid& target,
                                                    const OdometryOptions& options = {});
// The same from frames (pyramids built with default options and options.iterations.size() levels).
[[nodiscard]] OdometryResult estimate_rgbd_odometry(const RgbdFrame& source,
                                                    const RgbdFrame& target,
                                                    const OdometryOptions& options = {});

}  // namespace cloudforge
