#pragma once
// A sequence of RGB-D frames (depth + colour image files) fused into one TSDF volume at known
// camera poses.
#include <span>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "cloudforge/core/progress.hpp"
#include "cloudforge/rgbd/intrinsics.hpp"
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
  std::string depth;  // the frame's depth file
  Eigen::Isometry3d camera_to_world = Eigen::Isometry3d::Identity();
  std::size_t valid_pixels = 0;  // pixels with a depth used
};

struct RgbdFusion {
  TsdfVolume volume;
  std::vector<RgbdFrameReport> frames;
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

}  // namespace cloudforge
