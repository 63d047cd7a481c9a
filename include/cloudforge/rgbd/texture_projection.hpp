#pragma once
// Colouring a mesh from calibrated colour images: visibility through a z-buffer, per-vertex
// colours from the best view or a weighted blend of views.
//
// Views are given as two parallel lists: images[i] seen by cameras[i] (each image 8-bit grey,
// RGB or RGBA, of its camera's intrinsics' size; poses camera_to_world, rigid; no distortion).
// Image coordinates follow rgbd_to_cloud: pixel centres at integers.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "cloudforge/core/camera.hpp"
#include "cloudforge/core/image.hpp"
#include "cloudforge/core/named_values.hpp"
#include "cloudforge/core/triangle_mesh.hpp"
#include "cloudforge/rgbd/rasterize.hpp"

namespace cloudforge {

struct VisibilityOptions {
  // A surface point at camera depth z is visible when the z-buffer's depth at its pixel d has
  // |z - d| <= depth_tolerance_relative * z + depth_tolerance_absolute.
  double depth_tolerance_relative = 0.005;  // fraction of the depth, >= 0
  double depth_tolerance_absolute = 1e-4;   // metres, >= 0
  RasterOptions raster;                     // how the z-buffer is drawn (barycentrics ignored)
};

// Per vertex (1 = visible from the camera): finite, in front of the near plane, projecting inside
// the image, and at the depth the z-buffer holds at one of the (up to) four pixels around its
// projection (within the tolerance).
// `raster` is rasterize_mesh(mesh, camera...) (pass nullptr to have it drawn). Cost: one raster
// plus O(vertices). Throws InvalidArgument as rasterize_mesh, and for a raster of another size.
std::vector<std::uint8_t> visible_vertices(const TriangleMesh& mesh, const Camera& camera,
                                           const VisibilityOptions& options = {},
                                           const MeshRaster* raster = nullptr);
// Per face: front-facing (its normal towards the camera centre), with its three corners and its
// centroid visible as above. Occluded faces are not visible even when they would face the camera.
std::vector<std::uint8_t> visible_faces(const TriangleMesh& mesh, const Camera& camera,
                                        const VisibilityOptions& options = {},
                                        const MeshRaster* raster = nullptr);

enum class ViewSelection : std::uint8_t {
  Best,   // the visible view whose direction is closest to the vertex normal (largest cosine)
  Blend,  // visible views weighted by cosine x distance to a depth discontinuity or border
};
inline constexpr NamedValue<ViewSelection> kViewSelectionNames[] = {
    {ViewSelection::Best, "best"}, {ViewSelection::Blend, "blend"}};

struct VertexColorOptions {
  ViewSelection selection = ViewSelection::Best;
  VisibilityOptions visibility;
  // Views seeing the surface at a grazing angle (cosine between the normal and the direction to
  // the camera below this) are ignored; in [0, 1].
  double min_cosine = 0.05;
  // Blend: a view's weight ramps up linearly from 0 at a depth discontinuity (a neighbouring
  // pixel empty or deeper/shallower by more than the visibility tolerance) or the image border
  // to full at this distance; pixels, >= 0 (0: no ramp).
  double feather_pixels = 8;
  // The colour of vertices no view sees; unset: the mesh's own colour where it has one, else
  // black.
  std::optional<Rgb8> unseen_color;
};

struct VertexColorResult {
  std::vector<Rgb8> colors;        // one per vertex
  std::vector<std::int32_t> view;  // per vertex: the best (largest weight) view, -1 when unseen
  std::size_t unseen = 0;          // vertices no view sees
};

// Colours sampled bilinearly at each vertex's projection from the pixels around it that pass the
// depth test (weights renormalised: no occluder or background colour leaks in); vertices no face
// uses are unseen. Normals: the mesh's vertex_normals, else
// area-weighted face normals. Parallel over vertices (views in order), deterministic. Throws
// InvalidArgument naming the argument: "mesh" (invalid, or no triangles), "images" / "cameras"
// (different counts, none, an image not of its intrinsics' size or of an unsupported type),
// "camera_to_world" (not rigid), or an option out of range. Cost: one raster per view plus
// O(vertices x views).
VertexColorResult estimate_vertex_colors(const TriangleMesh& mesh, std::span<const Image> images,
                                         std::span<const Camera> cameras,
                                         const VertexColorOptions& options = {});
// The same, stored in mesh.vertex_colors.
VertexColorResult add_vertex_colors(TriangleMesh& mesh, std::span<const Image> images,
                                    std::span<const Camera> cameras,
                                    const VertexColorOptions& options = {});

}  // namespace cloudforge
