#pragma once
// The colour images of a fused frame sequence projected back onto the fused mesh: per-vertex
// colours or a UV texture atlas, from a subset of the frames spread along the sequence.
#include <cstddef>
#include <optional>
#include <span>

#include "cloudforge/core/image.hpp"
#include "cloudforge/core/named_values.hpp"
#include "cloudforge/core/triangle_mesh.hpp"
#include "cloudforge/rgbd/fusion.hpp"
#include "cloudforge/rgbd/texture_atlas.hpp"
#include "cloudforge/rgbd/texture_projection.hpp"

namespace cloudforge {

enum class FrameTexture { None, VertexColors, Atlas };
inline constexpr NamedValue<FrameTexture> kFrameTextureNames[] = {
    {FrameTexture::None, "none"},
    {FrameTexture::VertexColors, "vertex_colors"},
    {FrameTexture::Atlas, "atlas"}};

struct FrameTextureOptions {
  FrameTexture mode = FrameTexture::Atlas;
  // Views used, at most (>= 1): that many of the fused frames, evenly spaced along the sequence
  // (first and last included); each costs a colour image and a z-buffer in memory.
  std::size_t max_views = 24;
  VertexColorOptions vertex;  // VertexColors
  TextureAtlasOptions atlas;  // Atlas
};

// The views fusion would use: indices of fused frames (with a colour file), evenly spaced.
std::vector<std::size_t> texture_view_frames(std::span<const RgbdFrameFiles> files,
                                             std::span<const RgbdFrameReport> frames,
                                             std::size_t max_views);

// Colours `mesh` from the chosen frames' colour images at their fused poses, seen by the depth
// camera `intrinsics` (colour registered to depth, as fusion needs): VertexColors replaces
// vertex_colors; Atlas sets triangle_uvs and returns the atlas; None does nothing. Throws
// IoError naming a colour file that cannot be read or has another size, InvalidArgument for
// options out of range or when no fused frame has a colour image.
std::optional<Image> texture_from_frames(TriangleMesh& mesh, std::span<const RgbdFrameFiles> files,
                                         std::span<const RgbdFrameReport> frames,
                                         const PinholeIntrinsics& intrinsics,
                                         const FrameTextureOptions& options = {});

}  // namespace cloudforge
