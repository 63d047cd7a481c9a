#pragma once
// A sequence of RGB-D frames (depth + colour image files) fused into one TSDF volume: at known
// camera poses, or tracking the camera as it goes (KinectFusion: each frame registered to the
// model ray-cast from the last pose, or to the frame before, by RGB-D odometry).
#include <span>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "cloudforge/core/named_values.hpp"
#include "cloudforge/core/progress.hpp"
#include "cloudforge/rgbd/intrinsics.hpp"
#include "cloudforge/rgbd/odometry.hpp"
#include "cloudforge/rgbd/tsdf_volume.hpp"

namespace cloudforge {

struct RgbdFrameFiles {
  std::string depth;
  std::string colour;  // "" = none
};

// Frame i is depth[i] with colour[i] (lists as match_files gives them, in name order); colour may
// be empty (no colour). Throws InvalidArgument ("colour") when both are given with different
// counts, naming the counts and the first unpaired file.
std::vector<RgbdFrameFiles> pair_rgbd_frames(const std::vector<std::string>& depth,
                                             const std::vector<std::string>& colour);

struct RgbdFrameReport {
  std::string depth;                                                  // the frame's depth file
  Eigen::Isometry3d camera_to_world = Eigen::Isometry3d::Identity();  // given or tracked
  std::size_t valid_pixels = 0;                                       // pixels with a depth used
  bool fused = true;  // false: tracking lost this frame, it was left out
  // Tracking only: the odometry of this frame against its reference (the first frame has none).
  TrackingStatus status = TrackingStatus::Tracked;
  std::string reason;  // why the frame was lost, with the numbers; empty when tracked
  double fitness = 0, rmse = 0;
};

struct RgbdFusion {
  TsdfVolume volume;
  std::vector<RgbdFrameReport> frames;
  std::size_t lost() const;  // frames left out
};

// Reads every frame (io/image) and integrates it at its pose (camera -> world, one per frame):
// depth as the calibration's depth camera (its depth_scale unless options.depth_scale is set),
// colour of the depth image's size (colour is sampled at the depth pixel: register the colour
// to the depth camera first). Without colour files the volume keeps no colour. Throws IoError
// naming the frame's file for an unreadable image, a depth image of the wrong type or size for
// the calibration, or a colour image of another size; InvalidArgument ("poses") when the
// counts differ or a pose is not rigid, and for options out of range. Cancellable between
// frames through `progress`.
RgbdFusion fuse_rgbd_frames(std::span<const RgbdFrameFiles> frames,
                            const RgbdCalibration& calibration,
                            std::span<const Eigen::Isometry3d> poses, TsdfOptions options,
                            const Progress& progress = {});

// On the synthetic bunny orbit (tests, bench/compare_rgbd_trajectory.sh) frame-to-frame drifted
// less (2.9 mm RMS against 4.7) at a fifth of the cost: it is the default; frame-to-model is
// KinectFusion's choice, for sequences that come back to what the model already holds.
enum class RgbdTracking {
  FrameToFrame,  // against the last tracked frame's own depth
  FrameToModel,  // against the volume ray-cast from the last tracked pose
};
inline constexpr NamedValue<RgbdTracking> kRgbdTrackingNames[] = {
    {RgbdTracking::FrameToFrame, "frame_to_frame"}, {RgbdTracking::FrameToModel, "frame_to_model"}};

struct RgbdTrackingOptions {
  TsdfOptions tsdf;
  RgbdTracking tracking = RgbdTracking::FrameToFrame;
  // The solver's settings; `initial` is ignored (each frame is seeded by the motion of the one
  // before, a constant-velocity guess, then by no motion if that fails). photometric_weight > 0
  // needs colour images.
  OdometryOptions odometry;
  RgbdPyramidOptions pyramid;
  Eigen::Isometry3d first_pose = Eigen::Isometry3d::Identity();  // the first camera -> world
};

// The frames fused in order while the camera is tracked: the first at first_pose, each next one
// registered (source: the new frame; target: the model ray-cast at the last tracked pose, or
// that frame) and fused at the pose found. A frame whose odometry is not Tracked (too few
// pairs, low fitness, degenerate, excessive motion: see OdometryResult) is reported and left
// out, never fused; the next frame is tracked against the same reference. Depth scale and
// max_depth from options.tsdf (the calibration's scale for 16-bit images when unset); the
// odometry sees depths up to max_depth (4 m when 0). Errors as fuse_rgbd_frames; InvalidArgument
// naming the option for bad odometry or pyramid options. Deterministic whatever the thread count.
RgbdFusion track_and_fuse_rgbd_frames(std::span<const RgbdFrameFiles> frames,
                                      const RgbdCalibration& calibration,
                                      const RgbdTrackingOptions& options,
                                      const Progress& progress = {});

}  // namespace cloudforge
