// Per-vertex colours from calibrated views: views one after another (one z-buffer in memory),
// vertices in parallel, each vertex accumulating in view order (deterministic).
#include <algorithm>
#include <cmath>
#include <string>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/rgbd/texture_projection.hpp"
#include "rgbd/texture_views.hpp"

namespace cloudforge {
namespace {

struct VertexState {
  float best_weight = -1;  // the chosen view's cosine (Best) or blend weight (Blend)
  std::int32_t best_view = -1;
  float best_cosine = -1;
  std::int32_t best_cosine_view = -1;
  Eigen::Vector3f best_colour = Eigen::Vector3f::Zero();  // colour of the best-facing view
  double weight_sum = 0;
  Eigen::Vector3d colour_sum = Eigen::Vector3d::Zero();
};

void check_options(const VertexColorOptions& options) {
  rgbd::detail::check_visibility_options(options.visibility);
  if (!(options.min_cosine >= 0 && options.min_cosine <= 1)) {
    throw InvalidArgument("min_cosine",
                          "must be in [0, 1], got " + std::to_string(options.min_cosine));
  }
  if (!std::isfinite(options.feather_pixels) || options.feather_pixels < 0) {
    throw InvalidArgument("feather_pixels", "must be finite and >= 0 pixels");
  }
}

}  // namespace

VertexColorResult estimate_vertex_colors(const TriangleMesh& mesh, std::span<const Image> images,
                                         std::span<const Camera> cameras,
                                         const VertexColorOptions& options) {
  rgbd::detail::check_views(mesh, images, cameras);
  check_options(options);
  const std::vector<Eigen::Vector3f> normals =
      mesh.vertex_normals.empty() ? estimate_vertex_normals(mesh) : mesh.vertex_normals;
  const bool blend = options.selection == ViewSelection::Blend;
  std::vector<VertexState> state(mesh.vertices.size());
  // A vertex no face uses is not on the surface the z-buffer holds: it stays unseen.
  std::vector<std::uint8_t> used(mesh.vertices.size(), 0);
  for (const Triangle& t : mesh.triangles) used[t[0]] = used[t[1]] = used[t[2]] = 1;
  for (std::size_t view_index = 0; view_index < images.size(); ++view_index) {
    const rgbd::detail::ViewDepth view =
        rgbd::detail::make_view_depth(mesh, cameras[view_index], options.visibility, nullptr);
    const std::vector<float> distance = blend && options.feather_pixels > 0
                                            ? rgbd::detail::discontinuity_distance(view)
                                            : std::vector<float>{};
    const Image& image = images[view_index];
    parallel_for(mesh.vertices.size(), 2048, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) {
        if (!used[i]) continue;
        const Eigen::Vector3d p = mesh.vertices[i].cast<double>();
        const auto uv = rgbd::detail::visible_at(view, p);
        if (!uv) continue;
        const Eigen::Vector3f& n = normals[i];
        // A vertex without a normal (used by no face) counts as facing every view.
        const float cosine = n.allFinite() && n.squaredNorm() > 0
                                 ? n.normalized().dot((view.centre - p).normalized().cast<float>())
                                 : 1.0f;
        if (cosine < options.min_cosine) continue;
        const Eigen::Vector3f colour = rgbd::detail::sample_visible(image, *uv);
        VertexState& s = state[i];
        if (cosine > s.best_cosine) {
          s.best_cosine = cosine, s.best_colour = colour;
          s.best_cosine_view = static_cast<std::int32_t>(view_index);
        }
        float weight = cosine;
        if (blend && options.feather_pixels > 0) {
          const float d =
              distance[view.raster.index(static_cast<std::uint32_t>(std::lround(
                                             std::clamp(uv->uv.x(), 0.0, view.raster.width - 1.0))),
                                         static_cast<std::uint32_t>(std::lround(std::clamp(
                                             uv->uv.y(), 0.0, view.raster.height - 1.0))))];
          weight *= std::min(1.0f, d / static_cast<float>(options.feather_pixels));
        }
        if (weight > s.best_weight)
          s.best_weight = weight, s.best_view = static_cast<std::int32_t>(view_index);
        s.weight_sum += weight;
        s.colour_sum += static_cast<double>(weight) * colour.cast<double>();
      }
    });
  }
  VertexColorResult result;
  result.colors.resize(mesh.vertices.size());
  result.view.resize(mesh.vertices.size());
  for (std::size_t i = 0; i < state.size(); ++i) {
    const VertexState& s = state[i];
    result.view[i] = blend && s.weight_sum > 0 ? s.best_view : s.best_cosine_view;
    if (s.best_view < 0) {
      ++result.unseen;
      result.colors[i] = options.unseen_color.value_or(
          mesh.vertex_colors.empty() ? Rgb8{0, 0, 0} : mesh.vertex_colors[i]);
      continue;
    }
    // Blend falls back to the best-facing view where every weight is 0 (all views at a border).
    const Eigen::Vector3f c =
        blend && s.weight_sum > 0 ? (s.colour_sum / s.weight_sum).cast<float>() : s.best_colour;
    result.colors[i] = {rgbd::detail::to_byte(c.x()), rgbd::detail::to_byte(c.y()),
                        rgbd::detail::to_byte(c.z())};
  }
  return result;
}

VertexColorResult add_vertex_colors(TriangleMesh& mesh, std::span<const Image> images,
                                    std::span<const Camera> cameras,
                                    const VertexColorOptions& options) {
  VertexColorResult result = estimate_vertex_colors(mesh, images, cameras, options);
  mesh.vertex_colors = result.colors;
  return result;
}

}  // namespace cloudforge
