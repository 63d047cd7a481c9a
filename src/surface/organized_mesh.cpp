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

// Row r's part of the output, placed after rows 0..r-1 whatever thread made it; returns where
// each row starts (and, last, the total).
std::vector<std::size_t> concatenate(const std::vector<surface::detail::FaceRow>& rows,
                                     std::vector<Triangle> surface::detail::FaceRow::*part,
                                     std::vector<Triangle>& out) {
  std::vector<std::size_t> start(rows.size() + 1, 0);
  for (std::size_t r = 0; r < rows.size(); ++r) start[r + 1] = start[r] + (rows[r].*part).size();
  out.resize(start.back());
  parallel_for(rows.size(), 16, [&](std::size_t b, std::size_t e) {
    for (std::size_t r = b; r < e; ++r) {
      std::copy((rows[r].*part).begin(), (rows[r].*part).end(), out.begin() + start[r]);
    }
  });
  return start;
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

// Compacts the vertices to the pixels some face uses, in pixel order, renumbering the faces.
void compact(std::size_t pixels, const std::vector<std::size_t>& face_rows,
             const std::vector<std::size_t>& shadowed_rows, OrganizedMeshResult& result) {
  std::vector<std::uint32_t> index(pixels, 0);
  // Quad row r touches pixel rows r*step and (r+1)*step only: even rows, then odd rows, mark
  // disjoint pixels in parallel (row_start[r]: where row r's faces begin).
  const auto mark = [&](const std::vector<Triangle>& faces,
                        const std::vector<std::size_t>& row_start) {
    const std::size_t quad_rows = row_start.size() - 1;
    for (std::size_t parity = 0; parity < 2; ++parity) {
      parallel_for((quad_rows + 1 - parity) / 2, 4, [&](std::size_t b, std::size_t e) {
        for (std::size_t k = b; k < e; ++k) {
          const std::size_t r = 2 * k + parity;
          for (std::size_t f = row_start[r]; f < row_start[r + 1]; ++f) {
            for (std::uint32_t v : faces[f]) index[v] = 1;
          }
        }
      });
    }
  };
  mark(result.mesh.triangles, face_rows);
  mark(result.shadowed, shadowed_rows);
  std::uint32_t next = 0;
  for (std::size_t i = 0; i < pixels; ++i) {
    if (index[i] != 0) {
      index[i] = next++;
      result.vertex_pixels.push_back(static_cast<std::uint32_t>(i));
    }
  }
  const auto renumber = [&](std::vector<Triangle>& faces) {
    parallel_for(faces.size(), 1 << 14, [&](std::size_t b, std::size_t e) {
      for (std::size_t f = b; f < e; ++f) {
        for (std::uint32_t& v : faces[f]) v = index[v];
      }
    });
  };
  renumber(result.mesh.triangles);
  renumber(result.shadowed);
}

}  // namespace

OrganizedMeshResult organized_fast_mesh(const PointCloud& organized,
                                        const OrganizedMeshOptions& options) {
  check_options(options);
  check_cloud(organized);
  const std::size_t h = organized.height, step = options.pixel_step;
  const std::size_t quad_rows = h > step ? (h - 1) / step : 0;

  const surface::detail::FaceTests tests(organized, options);
  std::vector<surface::detail::FaceRow> rows(quad_rows);
  parallel_for(quad_rows, 4, [&](std::size_t b, std::size_t e) {
    for (std::size_t r = b; r < e; ++r) tests.triangulate_row(r * step, rows[r]);
  });

  OrganizedMeshResult result;
  for (const auto& row : rows) {
    result.quads += row.quads;
    result.too_long += row.too_long;
    result.at_grazing_angle += row.at_grazing_angle;
  }
  const auto face_rows = concatenate(rows, &surface::detail::FaceRow::faces, result.mesh.triangles);
  const auto shadowed_rows =
      concatenate(rows, &surface::detail::FaceRow::shadowed, result.shadowed);
  rows.clear();

  TriangleMesh& mesh = result.mesh;
  if (options.pixel_indices) {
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
  compact(organized.size(), face_rows, shadowed_rows, result);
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
