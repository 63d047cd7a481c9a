// Z-buffer rasterization: triangles clipped at the near plane, binned into bands of rows, each
// band drawn by one task in triangle order (deterministic whatever the thread count).
#include "cloudforge/rgbd/rasterize.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/rgbd/intrinsics.hpp"
#include "rgbd/raster_checks.hpp"

namespace cloudforge {
namespace {

constexpr std::uint32_t kBandRows = 16;
// Pixels: a centre this close outside an edge still counts as covered, so a vertex computed in
// float (rgbd_to_cloud's points) still covers its own pixel, and shared edges leave no cracks.
constexpr double kEdgeSlack = 1e-3;

// A corner after clipping: screen position, 1/z and its weights on the original triangle.
struct ScreenCorner {
  double x, y, inverse_z;
  Eigen::Vector3d weights;
};

struct ScreenTriangle {
  std::array<ScreenCorner, 3> corners;
  std::int64_t x0, x1, y0, y1;  // pixel bounding box, inclusive, inside the image
};

struct CameraCorner {
  Eigen::Vector3d p;
  Eigen::Vector3d weights;
};

class TriangleSetup {
 public:
  TriangleSetup(const TriangleMesh& mesh, const std::vector<Eigen::Vector3d>& camera_points,
                const PinholeIntrinsics& k, const RasterOptions& options)
      : mesh_(mesh), points_(camera_points), k_(k), options_(options) {}

  // The triangle's visible screen pieces (0 to 2 after clipping); returns how many.
  int operator()(std::size_t t, std::array<ScreenTriangle, 2>& out) const {
    const Triangle& tri = mesh_.triangles[t];
    std::array<CameraCorner, 3> in;
    for (int c = 0; c < 3; ++c) {
      in[static_cast<std::size_t>(c)] = {points_[tri[static_cast<std::size_t>(c)]],
                                         Eigen::Vector3d::Unit(c)};
      if (!in[static_cast<std::size_t>(c)].p.allFinite()) return 0;
    }
    std::array<CameraCorner, 4> poly;
    const int n = clip(in, poly);
    int pieces = 0;
    for (int i = 1; i + 1 < n; ++i) {
      if (screen_piece(
              {poly[0], poly[static_cast<std::size_t>(i)], poly[static_cast<std::size_t>(i + 1)]},
              out[static_cast<std::size_t>(pieces)])) {
        ++pieces;
      }
    }
    return pieces;
  }

 private:
  // Sutherland-Hodgman against z >= near: a triangle becomes 0, 3 or 4 corners.
  int clip(const std::array<CameraCorner, 3>& in, std::array<CameraCorner, 4>& out) const {
    const double near = options_.near_plane;
    int n = 0;
    for (std::size_t i = 0; i < 3; ++i) {
      const CameraCorner& a = in[i];
      const CameraCorner& b = in[(i + 1) % 3];
      const bool a_in = a.p.z() >= near, b_in = b.p.z() >= near;
      if (a_in) out[static_cast<std::size_t>(n++)] = a;
      if (a_in != b_in) {
        const double s = (near - a.p.z()) / (b.p.z() - a.p.z());
        CameraCorner c{a.p + s * (b.p - a.p), a.weights + s * (b.weights - a.weights)};
        c.p.z() = near;  // exactly on the plane, whatever the rounding
        out[static_cast<std::size_t>(n++)] = c;
      }
    }
    return n;
  }

  bool screen_piece(const std::array<CameraCorner, 3>& c, ScreenTriangle& out) const {
    double min_x = std::numeric_limits<double>::infinity(), max_x = -min_x;
    double min_y = min_x, max_y = -min_x;
    for (std::size_t i = 0; i < 3; ++i) {
      const double iz = 1.0 / c[i].p.z();
      ScreenCorner& s = out.corners[i];
      s = {k_.fx * c[i].p.x() * iz + k_.cx, k_.fy * c[i].p.y() * iz + k_.cy, iz, c[i].weights};
      min_x = std::min(min_x, s.x), max_x = std::max(max_x, s.x);
      min_y = std::min(min_y, s.y), max_y = std::max(max_y, s.y);
    }
    const auto& s = out.corners;
    const double area =
        (s[1].x - s[0].x) * (s[2].y - s[0].y) - (s[1].y - s[0].y) * (s[2].x - s[0].x);
    if (!(area != 0) || !std::isfinite(area)) return false;
    if (options_.cull_back_faces && area > 0) return false;  // y down: front faces have area < 0
    const double w = k_.width - 1.0, h = k_.height - 1.0;
    out.x0 = static_cast<std::int64_t>(std::ceil(std::clamp(min_x - kEdgeSlack, -1.0, w + 1)));
    out.x1 = static_cast<std::int64_t>(std::floor(std::clamp(max_x + kEdgeSlack, -1.0, w + 1)));
    out.y0 = static_cast<std::int64_t>(std::ceil(std::clamp(min_y - kEdgeSlack, -1.0, h + 1)));
    out.y1 = static_cast<std::int64_t>(std::floor(std::clamp(max_y + kEdgeSlack, -1.0, h + 1)));
    out.x0 = std::max<std::int64_t>(out.x0, 0), out.y0 = std::max<std::int64_t>(out.y0, 0);
    out.x1 = std::min<std::int64_t>(out.x1, k_.width - 1);
    out.y1 = std::min<std::int64_t>(out.y1, k_.height - 1);
    return out.x0 <= out.x1 && out.y0 <= out.y1;
  }

  const TriangleMesh& mesh_;
  const std::vector<Eigen::Vector3d>& points_;
  const PinholeIntrinsics& k_;
  const RasterOptions& options_;
};

// Draws rows [row0, row1] of one screen piece of triangle t into the raster.
void draw_piece(const ScreenTriangle& piece, std::uint32_t t, std::int64_t row0, std::int64_t row1,
                const RasterOptions& options, MeshRaster& raster) {
  const auto& s = piece.corners;
  const double area = (s[1].x - s[0].x) * (s[2].y - s[0].y) - (s[1].y - s[0].y) * (s[2].x - s[0].x);
  const double inverse_area = 1.0 / area;
  // l_i >= -slack_i <=> the centre is at most kEdgeSlack pixels outside the edge opposite i.
  auto slack = [&](const ScreenCorner& a, const ScreenCorner& b) {
    return -kEdgeSlack * std::hypot(b.x - a.x, b.y - a.y) / std::fabs(area);
  };
  const double slack0 = slack(s[1], s[2]), slack1 = slack(s[2], s[0]), slack2 = slack(s[0], s[1]);
  auto edge = [](const ScreenCorner& a, const ScreenCorner& b, double x, double y) {
    return (b.x - a.x) * (y - a.y) - (b.y - a.y) * (x - a.x);
  };
  for (std::int64_t y = std::max(row0, piece.y0); y <= std::min(row1, piece.y1); ++y) {
    for (std::int64_t x = piece.x0; x <= piece.x1; ++x) {
      const double px = static_cast<double>(x), py = static_cast<double>(y);
      const double l0 = edge(s[1], s[2], px, py) * inverse_area;
      const double l1 = edge(s[2], s[0], px, py) * inverse_area;
      const double l2 = edge(s[0], s[1], px, py) * inverse_area;
      if (l0 < slack0 || l1 < slack1 || l2 < slack2) continue;
      const double inverse_z = l0 * s[0].inverse_z + l1 * s[1].inverse_z + l2 * s[2].inverse_z;
      if (!(inverse_z > 0)) continue;
      const double z = 1.0 / inverse_z;
      if (options.far_plane > 0 && z > options.far_plane) continue;
      const std::size_t i =
          raster.index(static_cast<std::uint32_t>(x), static_cast<std::uint32_t>(y));
      const float zf = static_cast<float>(z);
      if (!(zf < raster.depth[i])) continue;  // ties keep the lower triangle index
      raster.depth[i] = zf;
      raster.triangle[i] = static_cast<std::int32_t>(t);
      if (options.barycentrics) {
        const Eigen::Vector3d w = (l0 * s[0].inverse_z * z) * s[0].weights +
                                  (l1 * s[1].inverse_z * z) * s[1].weights +
                                  (l2 * s[2].inverse_z * z) * s[2].weights;
        raster.barycentric[i] = w.cast<float>();
      }
    }
  }
}

void check_raster_options(const RasterOptions& options) {
  if (!std::isfinite(options.near_plane) || !(options.near_plane > 0)) {
    throw InvalidArgument(
        "near_plane", "must be finite and > 0 metres, got " + std::to_string(options.near_plane));
  }
  if (!std::isfinite(options.far_plane) || options.far_plane < 0 ||
      (options.far_plane > 0 && options.far_plane <= options.near_plane)) {
    throw InvalidArgument("far_plane", "must be 0 (no limit) or finite and > near_plane, got " +
                                           std::to_string(options.far_plane));
  }
}

}  // namespace

namespace rgbd::detail {

void check_raster_camera(const PinholeIntrinsics& intrinsics, const char* what) {
  if (intrinsics.width == 0 || intrinsics.height == 0) {
    throw InvalidArgument(what, "must give the image size (width and height > 0)");
  }
  check_intrinsics(intrinsics, 0, 0, what);
  check_undistorted(intrinsics, what);
}

}  // namespace rgbd::detail

MeshRaster rasterize_mesh(const TriangleMesh& mesh, const PinholeIntrinsics& intrinsics,
                          const Eigen::Isometry3d& camera_to_world, const RasterOptions& options) {
  mesh.validate();
  rgbd::detail::check_raster_camera(intrinsics, "intrinsics");
  check_rigid_pose(camera_to_world, "camera_to_world");
  check_raster_options(options);
  MeshRaster raster;
  raster.width = intrinsics.width, raster.height = intrinsics.height;
  const std::size_t pixels = static_cast<std::size_t>(raster.width) * raster.height;
  raster.depth.assign(pixels, std::numeric_limits<float>::infinity());
  raster.triangle.assign(pixels, -1);
  if (options.barycentrics) {
    raster.barycentric.assign(pixels,
                              Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()));
  }
  const Eigen::Isometry3d world_to_camera = camera_to_world.inverse(Eigen::Isometry);
  std::vector<Eigen::Vector3d> camera_points(mesh.vertices.size());
  parallel_for(camera_points.size(), 4096, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i)
      camera_points[i] = world_to_camera * mesh.vertices[i].cast<double>();
  });
  const TriangleSetup setup(mesh, camera_points, intrinsics, options);
  // Rows each triangle spans (first and last band), then triangles per band in index order.
  const std::size_t triangles = mesh.triangles.size();
  const std::uint32_t bands = (raster.height + kBandRows - 1) / kBandRows;
  std::vector<std::array<std::int32_t, 2>> span(triangles, {-1, -1});
  parallel_for(triangles, 1024, [&](std::size_t b, std::size_t e) {
    std::array<ScreenTriangle, 2> pieces;
    for (std::size_t t = b; t < e; ++t) {
      const int n = setup(t, pieces);
      if (n == 0) continue;
      std::int64_t y0 = pieces[0].y0, y1 = pieces[0].y1;
      if (n == 2) y0 = std::min(y0, pieces[1].y0), y1 = std::max(y1, pieces[1].y1);
      span[t] = {static_cast<std::int32_t>(y0 / kBandRows),
                 static_cast<std::int32_t>(y1 / kBandRows)};
    }
  });
  std::vector<std::size_t> band_start(bands + 1, 0);
  for (const auto& s : span) {
    for (std::int32_t band = s[0]; s[0] >= 0 && band <= s[1]; ++band)
      ++band_start[static_cast<std::size_t>(band) + 1];
  }
  for (std::uint32_t band = 0; band < bands; ++band) band_start[band + 1] += band_start[band];
  std::vector<std::uint32_t> band_triangles(band_start[bands]);
  std::vector<std::size_t> fill(band_start.begin(), band_start.end() - 1);
  for (std::size_t t = 0; t < triangles; ++t) {
    for (std::int32_t band = span[t][0]; span[t][0] >= 0 && band <= span[t][1]; ++band) {
      band_triangles[fill[static_cast<std::size_t>(band)]++] = static_cast<std::uint32_t>(t);
    }
  }
  parallel_for(bands, 1, [&](std::size_t b, std::size_t e) {
    std::array<ScreenTriangle, 2> pieces;
    for (std::size_t band = b; band < e; ++band) {
      const std::int64_t row0 = static_cast<std::int64_t>(band) * kBandRows;
      const std::int64_t row1 = std::min<std::int64_t>(row0 + kBandRows, raster.height) - 1;
      for (std::size_t k = band_start[band]; k < band_start[band + 1]; ++k) {
        const std::uint32_t t = band_triangles[k];
        const int n = setup(t, pieces);
        for (int p = 0; p < n; ++p)
          draw_piece(pieces[static_cast<std::size_t>(p)], t, row0, row1, options, raster);
      }
    }
  });
  for (float& z : raster.depth) {
    if (std::isinf(z)) z = std::numeric_limits<float>::quiet_NaN();
  }
  return raster;
}

}  // namespace cloudforge
