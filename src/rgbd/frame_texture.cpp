// Texturing a fused mesh from its own frames: a spread of views, read and handed to the texture
// projection (vertex colours or atlas).
#include "cloudforge/rgbd/frame_texture.hpp"

#include "cloudforge/core/error.hpp"
#include "cloudforge/io/image/image_io.hpp"

namespace cloudforge {

std::vector<std::size_t> texture_view_frames(std::span<const RgbdFrameFiles> files,
                                             std::span<const RgbdFrameReport> frames,
                                             std::size_t max_views) {
  if (max_views == 0) throw InvalidArgument("max_views", "must be at least 1");
  std::vector<std::size_t> usable;
  for (std::size_t i = 0; i < frames.size() && i < files.size(); ++i) {
    if (frames[i].fused && !files[i].colour.empty()) usable.push_back(i);
  }
  if (usable.size() <= max_views) return usable;
  std::vector<std::size_t> out;
  for (std::size_t j = 0; j < max_views; ++j) {
    // Evenly spaced, first and last included (one view: the middle one).
    const std::size_t at =
        max_views == 1 ? usable.size() / 2 : j * (usable.size() - 1) / (max_views - 1);
    out.push_back(usable[at]);
  }
  return out;
}

std::optional<Image> texture_from_frames(TriangleMesh& mesh, std::span<const RgbdFrameFiles> files,
                                         std::span<const RgbdFrameReport> frames,
                                         const PinholeIntrinsics& intrinsics,
                                         const FrameTextureOptions& options) {
  if (options.mode == FrameTexture::None) return std::nullopt;
  const std::vector<std::size_t> views = texture_view_frames(files, frames, options.max_views);
  if (views.empty()) throw InvalidArgument("texture", "no fused frame has a colour image");
  std::vector<Image> images;
  std::vector<Camera> cameras;
  for (std::size_t i : views) {
    images.push_back(read_image(files[i].colour));
    const Image& c = images.back();
    if (c.width != intrinsics.width || c.height != intrinsics.height) {
      throw IoError(files[i].colour, "is " + std::to_string(c.width) + " x " +
                                         std::to_string(c.height) + ", the depth camera's " +
                                         std::to_string(intrinsics.width) + " x " +
                                         std::to_string(intrinsics.height));
    }
    cameras.push_back({intrinsics, frames[i].camera_to_world});
  }
  if (options.mode == FrameTexture::VertexColors) {
    add_vertex_colors(mesh, images, cameras, options.vertex);
    return std::nullopt;
  }
  return std::move(add_texture_atlas(mesh, images, cameras, options.atlas).atlas);
}

}  // namespace cloudforge
