#pragma once
// TSDF fusion of depth (+ colour) frames in a sparse, hashed voxel volume (KinectFusion's
// truncated signed distance with voxel hashing, as Open3D's ScalableTSDFVolume): blocks of 8^3
// voxels allocated around the observed surface only, meshed by marching tetrahedra.
//
// Each voxel holds a float TSDF (signed distance / sdf_trunc, positive in front of the surface)
// and a float weight (the number of observations), plus an 8-bit RGB colour when with_color:
// 8 bytes per voxel without colour, 11 with it (colour in its own array).
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>

#include <Eigen/Geometry>

#include "cloudforge/core/camera.hpp"
#include "cloudforge/core/image.hpp"
#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/triangle_mesh.hpp"

namespace cloudforge {

struct TsdfOptions {
  double voxel_length = 0.01;  // metres, edge of one voxel, finite and > 0
  double sdf_trunc = 0.04;     // metres, truncation distance, finite and >= voxel_length
  // Metres per depth unit, finite and > 0; unset: 0.001 for a 16-bit image, 1 for a float one.
  std::optional<double> depth_scale;
  double max_depth = 0;    // metres, >= 0: deeper pixels are ignored; 0 = no limit
  bool with_color = true;  // keep an averaged colour per voxel (needs a colour image)
  // Blocks are allocated along the rays of every allocation_stride-th pixel in both directions
  // (>= 1; Open3D's depth_sampling_stride, 4 by default there): a block spans tens of pixels at
  // Kinect range, so 4 misses almost none and allocates 16x fewer rays; 1 misses none.
  std::uint32_t allocation_stride = 1;
  // A frame whose new blocks would take the volume's blocks beyond this is refused before they
  // are allocated (a voxel far too small, a truncation far too large, a wrong depth scale);
  // meshing needs about as much again. 4 GiB: 750 000 blocks with colour, a 7 m cube at 1 cm
  // fully allocated. 0 = no limit.
  std::uint64_t max_memory_bytes = 4ULL << 30;
};

class TsdfVolume {
 public:
  static constexpr int kBlockSide = 8;  // voxels along each edge of a block

  // Throws InvalidArgument naming the option for voxel_length, sdf_trunc, depth_scale,
  // max_depth or allocation_stride out of range.
  explicit TsdfVolume(const TsdfOptions& options = {});
  ~TsdfVolume();
  TsdfVolume(TsdfVolume&&) noexcept;
  TsdfVolume& operator=(TsdfVolume&&) noexcept;
  TsdfVolume(const TsdfVolume&) = delete;
  TsdfVolume& operator=(const TsdfVolume&) = delete;

  // Fuses one frame: allocates the blocks along every valid pixel's ray (every
  // allocation_stride-th) within +-sdf_trunc of its depth, then updates every voxel of every block
  // in the camera's frustum whose centre projects (nearest pixel) onto a valid depth d at camera
  // depth z with d - z >= -sdf_trunc: tsdf = min(1, (d - z) / sdf_trunc) averaged with weight 1 per
  // observation, colour averaged alike. Depth: one channel uint16 or float32, the intrinsics' size
  // (width/height 0: taken from the image), no distortion. Colour (when with_color; ignored
  // otherwise, may be null): 8-bit grey, RGB or RGBA of the depth image's size. Throws
  // InvalidArgument naming the argument ("depth", "colour", "intrinsics", "camera_to_world") when
  // any is invalid. Parallel over pixel rows and over blocks; the same volume whatever the thread
  // count.
  void integrate(const Image& depth, const Image* colour, const PinholeIntrinsics& intrinsics,
                 const Eigen::Isometry3d& camera_to_world);

  // The zero level set by marching tetrahedra (surface/marching_cubes.hpp's Kuhn split) over
  // every cube of voxel centres, across block borders, whose corners all have weight > 0: one
  // vertex per crossed edge, shared by every face around it; faces counter-clockwise seen from
  // in front of the surface; per-vertex colours interpolated along the edge when with_color.
  // The same mesh whatever the thread count; empty for an empty volume.
  TriangleMesh extract_mesh() const;
  // The zero crossings along the x, y and z voxel edges (both ends weight > 0), coloured when
  // with_color: a cloud sampling the surface about once per voxel.
  PointCloud extract_points() const;

  // What the volume shows a camera: per pixel the first zero crossing from in front (positive
  // to negative) of the trilinearly interpolated TSDF along the pixel's ray between min_depth
  // and max_depth (camera z, metres), found by stepping 0.8 truncation distances times the TSDF
  // (at least a voxel) and refined linearly between the two samples around it. An organized
  // cloud of the intrinsics' size in the camera's frame (sensor_pose identity): the point,
  // its normal (the normalised TSDF gradient, facing the camera) and, when with_color, the
  // trilinear colour; NaN where the ray meets no surface (or only back faces). This is the
  // model a new frame is tracked against (frame-to-model). Throws InvalidArgument naming the
  // argument for invalid or distorted intrinsics, a pose that is not rigid, or depths out of
  // range (0 < min_depth < max_depth, finite). Parallel over rows, the same whatever the thread
  // count.
  PointCloud raycast(const PinholeIntrinsics& intrinsics, const Eigen::Isometry3d& camera_to_world,
                     double min_depth, double max_depth) const;

  std::size_t block_count() const;
  // Bytes held by the blocks (voxel payload) and the hash map's entries and buckets.
  std::size_t memory_bytes() const;
  const TsdfOptions& options() const { return options_; }

  struct Store;  // the blocks and their hash map (src/rgbd/tsdf_store.hpp)

 private:
  TsdfOptions options_;
  std::unique_ptr<Store> store_;
};

}  // namespace cloudforge
