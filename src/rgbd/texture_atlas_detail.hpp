#pragma once
// Pieces of the texture atlas (private to rgbd/): face adjacency, rectangle packing, seam gains.
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "cloudforge/core/image.hpp"
#include "cloudforge/core/triangle_mesh.hpp"

namespace cloudforge::rgbd::detail {

// Faces sharing an edge with each face, in CSR form: neighbours of f are
// faces[offsets[f] .. offsets[f + 1]), ascending. Edges used by more than two faces join them all.
struct FaceAdjacency {
  std::vector<std::size_t> offsets;
  std::vector<std::uint32_t> faces;
};
FaceAdjacency face_adjacency(const TriangleMesh& mesh);

// An edge two faces of different charts share: its corners and the two faces.
struct SeamEdge {
  std::uint32_t a, b;          // vertices
  std::uint32_t face0, face1;  // face0 < face1
};
std::vector<SeamEdge> chart_borders(const TriangleMesh& mesh, std::span<const std::uint32_t> chart);

struct PackedRect {
  std::uint32_t width, height;  // texels, asked for
  std::uint32_t x = 0, y = 0;   // placed top-left corner
};
// Shelf packing, tallest first (ties: wider, then lower index), into a strip whose width is the
// larger of the widest rectangle and sqrt(1.1 x total area) (rounded up to a power of two when
// asked). Returns the atlas size {width, height} (height rounded up alike).
Eigen::Vector2i pack_shelves(std::vector<PackedRect>& rects, bool power_of_two);

// One colour sample pair across a seam: chart i saw colour ci, chart j colour cj, at one point.
struct SeamSample {
  std::uint32_t chart_i, chart_j;
  Eigen::Vector3f colour_i, colour_j;
};
// Per-chart RGB gains minimising sum (g_i c_i - g_j c_j)^2 + regularization x (each chart's own
// squared colours) x (g - 1)^2, clamped to [0.2, 5]; charts without samples keep gain 1.
std::vector<Eigen::Vector3f> solve_seam_gains(std::size_t charts,
                                              std::span<const SeamSample> samples,
                                              double regularization);

struct ChartSource {
  const Image& image;
  const std::vector<std::int32_t>& pixel_faces;  // the view's z-buffer faces
  const std::vector<std::uint32_t>& face_chart;
  std::uint32_t chart;
};

// A chart's texels (row-major, width x height): texel (x, y) is image position origin + (x, y) /
// scale, sampled bilinearly from the pixels whose visible face belongs to the chart (no occluder
// or neighbouring surface bleeds in); texels with none such take the mean of filled 4-neighbours,
// `passes` times (the gutter's dilation), and any left the plain bilinear sample.
std::vector<Eigen::Vector3f> fill_chart(const ChartSource& source, const Eigen::Vector2d& origin,
                                        double scale, std::uint32_t width, std::uint32_t height,
                                        std::uint32_t passes);

}  // namespace cloudforge::rgbd::detail
