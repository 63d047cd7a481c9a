#pragma once
// A built-in scene to photograph: a textured floor, back wall and three boxes, with a solid
// (3D) multi-octave value-noise texture so that every surface has features at several scales.
// Rendered by ray casting through a pinhole camera with 2x2 supersampling, it gives structure
// from motion photographs with exactly known cameras (tests, and the README's photo example).
// Coordinates: metres, z up; cameras look down their +z, x right, y down (COLMAP's convention);
// pixel centres at integer + 0.5.
#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

#include "cloudforge/core/camera.hpp"
#include "cloudforge/core/image.hpp"

namespace cloudforge {

struct PhotoSceneOptions {
  std::uint32_t width = 640, height = 480;  // pixels
  double focal = 520;                       // pixels (fx = fy), principal point at the centre
  std::size_t views = 8;                    // photographs on an arc in front of the scene, >= 1
  double arc_deg = 60;                      // degrees the arc spans, centred on the wall's normal
  std::uint64_t seed = 1;                   // texture seed
};

// The intrinsics every view shares (cx = width / 2, cy = height / 2 in COLMAP's convention).
PinholeIntrinsics photo_scene_intrinsics(const PhotoSceneOptions& options);

// World -> camera transform of each view: on an arc of radius 9 m at 1.6 m height, looking at
// the middle of the scene.
std::vector<Eigen::Isometry3d> photo_scene_world_to_camera(const PhotoSceneOptions& options);

// The scene seen from `world_to_camera`: 8-bit RGB, the background (no hit) mid grey.
Image render_photo_scene(const PhotoSceneOptions& options,
                         const Eigen::Isometry3d& world_to_camera);

}  // namespace cloudforge
