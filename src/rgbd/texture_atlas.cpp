// UV texture atlas: per-face view labels (smoothed), charts, shelf-packed image rectangles,
// bilinear copies, per-chart seam gains.
#include "cloudforge/rgbd/texture_atlas.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "rgbd/texture_atlas_detail.hpp"
#include "rgbd/texture_views.hpp"

namespace cloudforge {
namespace {

namespace d = rgbd::detail;

void check_options(const TextureAtlasOptions& o) {
  d::check_visibility_options(o.visibility);
  auto range = [](double value, double lo, double hi, const char* name, const char* unit) {
    if (!(value >= lo && value <= hi)) {
      throw InvalidArgument(name, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                                      "]" + unit + ", got " + std::to_string(value));
    }
  };
  range(o.min_cosine, 0, 1, "min_cosine", "");
  range(o.smoothing_passes, 0, 100, "smoothing_passes", "");
  range(o.smoothing_cosine, 0, 1, "smoothing_cosine", "");
  range(o.gutter, 1, 64, "gutter", " pixels");
  range(o.max_size, 64, 16384, "max_size", " pixels");
  if (!(o.texels_per_pixel > 0 && o.texels_per_pixel <= 16)) {
    throw InvalidArgument("texels_per_pixel",
                          "must be in (0, 16], got " + std::to_string(o.texels_per_pixel));
  }
  if (!std::isfinite(o.gain_regularization) || o.gain_regularization < 0) {
    throw InvalidArgument("gain_regularization", "must be finite and >= 0");
  }
}

// Per face and view, the cosine at which the view sees it (-1: hidden or too grazing); per view
// the z-buffer's face of each pixel goes to `pixel_faces`.
std::vector<float> face_view_cosines(const TriangleMesh& mesh, std::span<const Camera> cameras,
                                     const TextureAtlasOptions& options,
                                     std::vector<std::vector<std::int32_t>>& pixel_faces) {
  const std::size_t faces = mesh.triangles.size(), views = cameras.size();
  const std::vector<Eigen::Vector3f> normals = d::face_normals(mesh);
  std::vector<float> cosine(faces * views, -1.0f);
  for (std::size_t v = 0; v < views; ++v) {
    const d::ViewDepth view = d::make_view_depth(mesh, cameras[v], options.visibility, nullptr);
    parallel_for(faces, 2048, [&](std::size_t b, std::size_t e) {
      for (std::size_t t = b; t < e; ++t) {
        Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
        bool visible = true;
        for (std::uint32_t i : mesh.triangles[t]) {
          const Eigen::Vector3d p = mesh.vertices[i].cast<double>();
          centroid += p / 3.0;
          visible = visible && d::visible_at(view, p).has_value();
        }
        if (!visible || !d::visible_at(view, centroid)) continue;
        const float c = normals[t].dot((view.centre - centroid).normalized().cast<float>());
        if (c >= options.min_cosine && c > 0) cosine[t * views + v] = c;
      }
    });
    pixel_faces.push_back(view.raster.triangle);
  }
  return cosine;
}

std::vector<std::int32_t> choose_views(std::span<const float> cosine, std::size_t views,
                                       const d::FaceAdjacency& adjacency,
                                       const TextureAtlasOptions& options) {
  const std::size_t faces = cosine.size() / views;
  std::vector<std::int32_t> label(faces, -1);
  std::vector<float> best(faces, -1.0f);
  for (std::size_t t = 0; t < faces; ++t) {
    for (std::size_t v = 0; v < views; ++v) {
      if (cosine[t * views + v] > best[t])
        best[t] = cosine[t * views + v], label[t] = static_cast<std::int32_t>(v);
    }
  }
  // Gauss-Seidel passes in face order (serial, so deterministic; simultaneous updates would let
  // two faces on a border swap labels and fragment the charts).
  std::vector<std::uint32_t> votes(views);
  for (std::uint32_t pass = 0; pass < options.smoothing_passes; ++pass) {
    for (std::size_t t = 0; t < faces; ++t) {
      if (label[t] < 0) continue;
      std::fill(votes.begin(), votes.end(), 0u);
      std::uint32_t neighbours = 0;
      for (std::size_t k = adjacency.offsets[t]; k < adjacency.offsets[t + 1]; ++k) {
        const std::int32_t l = label[adjacency.faces[k]];
        if (l >= 0) ++votes[static_cast<std::size_t>(l)], ++neighbours;
      }
      const auto top =
          static_cast<std::size_t>(std::max_element(votes.begin(), votes.end()) - votes.begin());
      if (2 * votes[top] <= neighbours || static_cast<std::int32_t>(top) == label[t]) continue;
      const float c = cosine[t * views + top];
      if (c > 0 && c >= best[t] - options.smoothing_cosine)
        label[t] = static_cast<std::int32_t>(top);
    }
  }
  return label;
}

// Connected components of same-view faces, numbered in order of their lowest face; unseen faces
// get the number `count` (returned).
std::size_t label_charts(std::span<const std::int32_t> view, const d::FaceAdjacency& adjacency,
                         std::vector<std::uint32_t>& chart) {
  constexpr std::uint32_t kNone = UINT32_MAX;
  chart.assign(view.size(), kNone);
  std::uint32_t count = 0;
  std::vector<std::uint32_t> stack;
  for (std::size_t seed = 0; seed < view.size(); ++seed) {
    if (chart[seed] != kNone || view[seed] < 0) continue;
    chart[seed] = count;
    stack.assign(1, static_cast<std::uint32_t>(seed));
    while (!stack.empty()) {
      const std::uint32_t f = stack.back();
      stack.pop_back();
      for (std::size_t k = adjacency.offsets[f]; k < adjacency.offsets[f + 1]; ++k) {
        const std::uint32_t g = adjacency.faces[k];
        if (chart[g] == kNone && view[g] == view[seed]) chart[g] = count, stack.push_back(g);
      }
    }
    ++count;
  }
  for (std::uint32_t& c : chart) {
    if (c == kNone) c = count;
  }
  return count;
}

struct ChartBox {
  std::int32_t view = -1;
  Eigen::Vector2d low{1e300, 1e300}, high{-1e300, -1e300};  // image pixel bounding box
};

Eigen::Vector2d project(const Camera& camera, const Eigen::Isometry3d& world_to_camera,
                        const Eigen::Vector3f& point) {
  const Eigen::Vector3d p = world_to_camera * point.cast<double>();
  const PinholeIntrinsics& k = camera.intrinsics;
  return {k.fx * p.x() / p.z() + k.cx, k.fy * p.y() / p.z() + k.cy};
}

}  // namespace

TextureAtlasResult estimate_texture_atlas(const TriangleMesh& mesh, std::span<const Image> images,
                                          std::span<const Camera> cameras,
                                          const TextureAtlasOptions& options) {
  d::check_views(mesh, images, cameras);
  check_options(options);
  const std::size_t faces = mesh.triangles.size(), views = images.size();
  std::vector<Eigen::Isometry3d> world_to_camera;
  for (const Camera& c : cameras)
    world_to_camera.push_back(c.camera_to_world.inverse(Eigen::Isometry));
  const d::FaceAdjacency adjacency = d::face_adjacency(mesh);
  TextureAtlasResult result;
  std::vector<std::vector<std::int32_t>> pixel_faces;
  result.face_view = choose_views(face_view_cosines(mesh, cameras, options, pixel_faces), views,
                                  adjacency, options);
  const std::size_t charts = label_charts(result.face_view, adjacency, result.face_chart);
  result.chart_count = charts;
  result.unseen_faces =
      static_cast<std::size_t>(std::count(result.face_view.begin(), result.face_view.end(), -1));
  std::vector<ChartBox> boxes(charts);
  for (std::size_t t = 0; t < faces; ++t) {
    if (result.face_view[t] < 0) continue;
    ChartBox& box = boxes[result.face_chart[t]];
    box.view = result.face_view[t];
    const auto v = static_cast<std::size_t>(box.view);
    for (std::uint32_t i : mesh.triangles[t]) {
      const Eigen::Vector2d p = project(cameras[v], world_to_camera[v], mesh.vertices[i]);
      box.low = box.low.cwiseMin(p), box.high = box.high.cwiseMax(p);
    }
  }
  // Rectangles at scale s: chart texels plus the gutter; the last one is the unseen block.
  const double gutter = options.gutter;
  double scale = options.texels_per_pixel;
  std::vector<d::PackedRect> rects;
  Eigen::Vector2i size;
  for (int attempt = 0;; ++attempt) {
    rects.clear();
    for (const ChartBox& box : boxes) {
      const Eigen::Vector2d extent = (box.high - box.low) * scale;
      rects.push_back({static_cast<std::uint32_t>(std::ceil(extent.x() + 2 * gutter)) + 1,
                       static_cast<std::uint32_t>(std::ceil(extent.y() + 2 * gutter)) + 1});
    }
    const auto block = static_cast<std::uint32_t>(2 * gutter + 2);
    rects.push_back({block, block});
    size = d::pack_shelves(rects, options.power_of_two);
    const auto largest = static_cast<std::uint32_t>(size.maxCoeff());
    if (largest <= options.max_size) break;
    if (attempt == 30) throw InvalidArgument("max_size", "the charts' gutters alone do not fit");
    scale *= std::min(0.9, static_cast<double>(options.max_size) / largest);
  }
  result.texels_per_pixel = scale;
  const auto width = static_cast<std::uint32_t>(size.x()),
             height = static_cast<std::uint32_t>(size.y());
  // Where image position p of chart c lands in the atlas (texel coordinates, centres at integers).
  auto to_texel = [&](std::size_t c, const Eigen::Vector2d& p) -> Eigen::Vector2d {
    const Eigen::Vector2d origin = boxes[c].low - Eigen::Vector2d::Constant(gutter / scale);
    return Eigen::Vector2d(rects[c].x, rects[c].y) + (p - origin) * scale;
  };
  auto to_uv = [&](const Eigen::Vector2d& texel) {
    return Eigen::Vector2f(static_cast<float>((texel.x() + 0.5) / width),
                           static_cast<float>(1.0 - (texel.y() + 0.5) / height));
  };
  result.triangle_uvs.resize(3 * faces);
  const d::PackedRect& unseen = rects.back();
  const Eigen::Vector2f unseen_uv = to_uv(
      Eigen::Vector2d(unseen.x + unseen.width / 2.0 - 0.5, unseen.y + unseen.height / 2.0 - 0.5));
  for (std::size_t t = 0; t < faces; ++t) {
    for (std::size_t k = 0; k < 3; ++k) {
      if (result.face_view[t] < 0) {
        result.triangle_uvs[3 * t + k] = unseen_uv;
        continue;
      }
      const auto v = static_cast<std::size_t>(result.face_view[t]);
      const Eigen::Vector2d p =
          project(cameras[v], world_to_camera[v], mesh.vertices[mesh.triangles[t][k]]);
      result.triangle_uvs[3 * t + k] = to_uv(to_texel(result.face_chart[t], p));
    }
  }
  result.chart_gain.assign(charts, Eigen::Vector3f::Ones());
  if (options.level_seams && charts > 1) {
    std::vector<d::SeamSample> samples;
    for (const d::SeamEdge& edge : d::chart_borders(mesh, result.face_chart)) {
      const std::uint32_t ci = result.face_chart[edge.face0], cj = result.face_chart[edge.face1];
      if (ci >= charts || cj >= charts) continue;  // a border with unseen faces
      const auto vi = static_cast<std::size_t>(boxes[ci].view),
                 vj = static_cast<std::size_t>(boxes[cj].view);
      for (int s = 1; s <= 5; ++s) {
        const float w = static_cast<float>(s) / 6.0f;
        const Eigen::Vector3f p = (1 - w) * mesh.vertices[edge.a] + w * mesh.vertices[edge.b];
        const Eigen::Vector2d pi = project(cameras[vi], world_to_camera[vi], p);
        const Eigen::Vector2d pj = project(cameras[vj], world_to_camera[vj], p);
        samples.push_back({ci, cj, d::sample_rgb(images[vi], pi.x(), pi.y()),
                           d::sample_rgb(images[vj], pj.x(), pj.y())});
      }
    }
    result.chart_gain = d::solve_seam_gains(charts, samples, options.gain_regularization);
  }
  result.atlas = Image::make(width, height, 3, PixelType::UInt8);
  Image& atlas = result.atlas;
  parallel_for(rects.size(), 1, [&](std::size_t b, std::size_t e) {
    for (std::size_t c = b; c < e; ++c) {
      const d::PackedRect& r = rects[c];
      if (c == charts) {
        for (std::uint32_t y = r.y; y < r.y + r.height; ++y) {
          for (std::uint32_t x = r.x; x < r.x + r.width; ++x) {
            const Rgb8 u = options.unseen_color;
            atlas.at<std::uint8_t>(x, y, 0) = u.r, atlas.at<std::uint8_t>(x, y, 1) = u.g;
            atlas.at<std::uint8_t>(x, y, 2) = u.b;
          }
        }
        continue;
      }
      const auto v = static_cast<std::size_t>(boxes[c].view);
      const Eigen::Vector2d origin = boxes[c].low - Eigen::Vector2d::Constant(gutter / scale);
      const d::ChartSource source{images[v], pixel_faces[v], result.face_chart,
                                  static_cast<std::uint32_t>(c)};
      const std::vector<Eigen::Vector3f> texels =
          fill_chart(source, origin, scale, r.width, r.height, options.gutter);
      for (std::uint32_t y = 0; y < r.height; ++y) {
        for (std::uint32_t x = 0; x < r.width; ++x) {
          const Eigen::Vector3f colour =
              texels[static_cast<std::size_t>(y) * r.width + x].cwiseProduct(result.chart_gain[c]);
          for (std::uint32_t k = 0; k < 3; ++k)
            atlas.at<std::uint8_t>(r.x + x, r.y + y, k) = d::to_byte(colour[k]);
        }
      }
    }
  });
  return result;
}

TextureAtlasResult add_texture_atlas(TriangleMesh& mesh, std::span<const Image> images,
                                     std::span<const Camera> cameras,
                                     const TextureAtlasOptions& options) {
  TextureAtlasResult result = estimate_texture_atlas(mesh, images, cameras, options);
  mesh.triangle_uvs = result.triangle_uvs;
  return result;
}

}  // namespace cloudforge
