// Organized fast mesh: per-quad face candidates of the pixel grid, the edge-length and shadow
// limits, then rows concatenated in order and the used pixels gathered into vertices.
#include "cloudforge/surface/organized_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "surface/organized_faces.hpp"

namespace cloudforge {
namespace {

void check_options(const OrganizedMeshOptions& o) {
  if (o.pixel_step < 1 || o.pixel_step > 65536) {
    throw InvalidArgument("pixel_step",
                          "must be in [1, 65536], got " + std::to_string(o.pixel_step));
  }
  const auto coefficient = [](const char* name, double v) {
    if (!std::isfinite(v) || v < 0) {
      throw InvalidArgument(name, "must be finite and >= 0, got " + std::to_string(v));
    }
  };
  coefficient("max_edge_length", o.max_edge_length);
  coefficient("max_edge_length_per_depth", o.max_edge_length_per_depth);
  coefficient("max_edge_length_per_depth2", o.max_edge_length_per_depth2);
  if (!(o.shadow_angle_deg >= 0 && o.shadow_angle_deg < 90)) {
    throw InvalidArgument("shadow_angle_deg",
                          "must be in [0, 90), got " + std::to_string(o.shadow_angle_deg));
  }
  if (name_of<OrganizedTriangulation>(kOrganizedTriangulationNames, o.triangulation).empty()) {
    throw InvalidArgument("triangulation",
                          "is not one of adaptive_cut, left_cut, right_cut, quads");
  }
}

void check_cloud(const PointCloud& cloud) {
  if (!cloud.is_organized()) {
    throw InvalidArgument(
        "cloud",
        "organized_fast_mesh needs an organized cloud (height > 1, one point per pixel), "
        "got height " +
            std::to_string(cloud.height) +
            ": read an organized PCD (an RGB-D frame, a stereo scan), scan with "
            "synth.range_scan, and keep filters' keep_organized on");
  }
  cloud.validate();
  if (cloud.size() > std::numeric_limits<std::uint32_t>::max()) {
    throw InvalidArgument("cloud", "has more pixels than 32-bit vertex indices address");
  }
}

using surface::detail::FaceRow;

// Each row's part of the output after rows 0..r-1 whatever thread made it, its vertex indices
// mapped through `index` (none: pixel indices kept).
void concatenate(const std::vector<FaceRow>& rows, std::vector<Triangle> FaceRow::*part,
                 const std::vector<std::uint32_t>* index, std::vector<Triangle>& out) {
  std::vector<std::size_t> start(rows.size() + 1, 0);
  for (std::size_t r = 0; r < rows.size(); ++r) start[r + 1] = start[r] + (rows[r].*part).size();
  out.resize(start.back());
  parallel_for(rows.size(), 8, [&](std::size_t b, std::size_t e) {
    for (std::size_t r = b; r < e; ++r) {
      Triangle* to = out.data() + start[r];
      if (index == nullptr) {
        std::copy((rows[r].*part).begin(), (rows[r].*part).end(), to);
        continue;
      }
      for (const Triangle& f : rows[r].*part)
        *to++ = {(*index)[f[0]], (*index)[f[1]], (*index)[f[2]]};
    }
  });
}

template <typename T>
std::vector<T> gather(const std::vector<T>& from, const std::vector<std::uint32_t>& pixels) {
  if (from.empty()) return {};
  std::vector<T> out(pixels.size());
  parallel_for(pixels.size(), 1 << 14, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) out[i] = from[pixels[i]];
  });
  return out;
}

// The new index of each pixel some face (kept or stored shadowed) uses, in pixel order; the used
// pixels go to `pixels`.
std::vector<std::uint32_t> compact_index(std::size_t n, const std::vector<FaceRow>& rows,
                                         std::vector<std::uint32_t>& pixels) {
  std::vector<std::uint32_t> index(n, 0);
  // Quad row r touches pixel rows r*step and (r+1)*step only: even rows, then odd rows, mark
  // disjoint pixels in parallel.
  for (std::size_t parity = 0; parity < 2; ++parity) {
    parallel_for((rows.size() + 1 - parity) / 2, 4, [&](std::size_t b, std::size_t e) {
      for (std::size_t k = b; k < e; ++k) {
        const FaceRow& row = rows[2 * k + parity];
        for (const auto* faces : {&row.faces, &row.shadowed}) {
          for (const Triangle& f : *faces) index[f[0]] = index[f[1]] = index[f[2]] = 1;
        }
      }
    });
  }
  std::uint32_t next = 0;
  for (std::size_t i = 0; i < n; ++i) next += index[i];
  pixels.resize(next);
  next = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (index[i] == 0) continue;
    pixels[next] = static_cast<std::uint32_t>(i);
    index[i] = next++;
  }
  return index;
}

}  // namespace

OrganizedMeshResult organized_fast_mesh(const PointCloud& organized,
                                        const OrganizedMeshOptions& options) {
  check_options(options);
  check_cloud(organized);
  const std::size_t h = organized.height, step = options.pixel_step;
  const std::size_t quad_rows = h > step ? (h - 1) / step : 0;

  const surface::detail::FaceTests tests(organized, options);
  std::vector<FaceRow> rows(quad_rows);
  parallel_for(quad_rows, 4, [&](std::size_t b, std::size_t e) {
    for (std::size_t r = b; r < e; ++r) tests.triangulate_row(r * step, rows[r]);
  });

  OrganizedMeshResult result;
  for (const auto& row : rows) {
    result.quads += row.quads;
    result.too_long += row.too_long;
    result.at_grazing_angle += row.at_grazing_angle;
  }
  TriangleMesh& mesh = result.mesh;
  if (options.pixel_indices) {
    concatenate(rows, &FaceRow::faces, nullptr, mesh.triangles);
    concatenate(rows, &FaceRow::shadowed, nullptr, result.shadowed);
    rows.clear();
    result.vertex_pixels.resize(organized.size());
    for (std::size_t i = 0; i < organized.size(); ++i) {
      result.vertex_pixels[i] = static_cast<std::uint32_t>(i);
    }
    mesh.vertices = organized.points;
    mesh.vertex_normals = organized.normals;
    mesh.vertex_colors = organized.colors;
    mesh.vertex_extra = organized.extra;
    return result;
  }
  const std::vector<std::uint32_t> index =
      compact_index(organized.size(), rows, result.vertex_pixels);
  concatenate(rows, &FaceRow::faces, &index, mesh.triangles);
  concatenate(rows, &FaceRow::shadowed, &index, result.shadowed);
  rows.clear();
  mesh.vertices = gather(organized.points, result.vertex_pixels);
  mesh.vertex_normals = gather(organized.normals, result.vertex_pixels);
  mesh.vertex_colors = gather(organized.colors, result.vertex_pixels);
  if (!organized.extra.empty()) {
    const std::vector<std::size_t> picks(result.vertex_pixels.begin(), result.vertex_pixels.end());
    mesh.vertex_extra = organized.extra;
    mesh.vertex_extra.select(picks);
  }
  return result;
}

}  // namespace cloudforge
