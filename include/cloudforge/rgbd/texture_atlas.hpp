#pragma once
// A UV texture atlas for a mesh from calibrated colour images (views as in
// texture_projection.hpp: images[i] seen by cameras[i]).
//
// 1. Each face takes the visible view (visible_faces) it faces best (largest cosine between its
//    normal and the direction to the camera); optional label smoothing passes then let a face
//    take the view most of its edge neighbours use when that costs little in cosine.
// 2. Charts: connected components (across shared edges) of faces with the same view.
// 3. Each chart's projection into its view (its pixel bounding box plus a gutter) is copied,
//    scaled by texels_per_pixel, into one RGB atlas, rectangles shelf-packed tallest first; the
//    gutter holds the image around the chart, so bilinear lookups near a chart's edge do not
//    bleed. Faces no view sees share one small block of unseen_color.
// 4. Seam levelling: per chart and channel a gain, solved by least squares so that colours
//    sampled on both sides of every chart border (at points along the shared edges, from each
//    side's own view) agree, with a weak pull of every gain towards 1; each chart's texels are
//    multiplied by its gains. This removes exposure / white-balance differences between views.
//
// UV convention: triangle_uvs (u, v) in [0, 1], origin at the bottom left of the image, v up (as
// OBJ and PLY; write_gltf flips v for glTF). Atlas texel (x, y) (row y from the top, centres at
// integers) is at u = (x + 0.5) / width, v = 1 - (y + 0.5) / height.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "cloudforge/core/camera.hpp"
#include "cloudforge/core/image.hpp"
#include "cloudforge/core/triangle_mesh.hpp"
#include "cloudforge/rgbd/texture_projection.hpp"

namespace cloudforge {

struct TextureAtlasOptions {
  VisibilityOptions visibility;
  // Views seeing a face at a cosine below this are not used for it; in [0, 1].
  double min_cosine = 0.05;
  // Label smoothing: passes (0 = none) in which a face switches to the view most of its
  // neighbours hold when its cosine there is within smoothing_cosine of its best; in [0, 100].
  std::uint32_t smoothing_passes = 3;
  double smoothing_cosine = 0.2;  // in [0, 1]
  double texels_per_pixel = 1.0;  // atlas resolution relative to the views', in (0, 16]
  std::uint32_t gutter = 2;       // pixels of image kept around each chart, in [1, 64]
  // The atlas's larger side at most; charts are scaled down (texels_per_pixel reduced) until they
  // fit. In [64, 16384].
  std::uint32_t max_size = 8192;
  bool power_of_two = true;           // atlas sides rounded up to powers of two
  bool level_seams = true;            // solve and apply per-chart gains (step 4)
  double gain_regularization = 0.05;  // weight of the pull of each gain towards 1, >= 0
  Rgb8 unseen_color{128, 128, 128};
};

struct TextureAtlasResult {
  Image atlas;                                // 8-bit RGB
  std::vector<Eigen::Vector2f> triangle_uvs;  // 3 per triangle (corners in order)
  std::vector<std::int32_t> face_view;        // per face: its view, -1 when no view sees it
  std::vector<std::uint32_t> face_chart;      // per face: its chart (unseen faces: chart_count)
  std::size_t chart_count = 0;                // charts of seen faces
  std::size_t unseen_faces = 0;
  double texels_per_pixel = 0;              // the scale used (smaller than asked when shrunk)
  std::vector<Eigen::Vector3f> chart_gain;  // per chart, RGB gains (all 1 without levelling)
};

// Builds the atlas and UVs. Parallel (per-face choices, per-chart copies), deterministic.
// Throws InvalidArgument as estimate_vertex_colors ("mesh", "images", "cameras", ...) and for
// options out of range. Cost: one raster per view, O(faces x views), the atlas's texels.
TextureAtlasResult estimate_texture_atlas(const TriangleMesh& mesh, std::span<const Image> images,
                                          std::span<const Camera> cameras,
                                          const TextureAtlasOptions& options = {});
// The same, with the UVs stored in mesh.triangle_uvs; returns the result (atlas included).
TextureAtlasResult add_texture_atlas(TriangleMesh& mesh, std::span<const Image> images,
                                     std::span<const Camera> cameras,
                                     const TextureAtlasOptions& options = {});

}  // namespace cloudforge
