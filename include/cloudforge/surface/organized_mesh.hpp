#pragma once
// Fast triangulation of an organized cloud (a depth image's points): neighbouring pixels are
// joined into triangles, with PCL's OrganizedFastMesh semantics (Holz and Behnke 2012). Each quad
// of the pixel grid (pixels (x, y), (x + s, y), (x, y + s), (x + s, y + s), s = pixel_step) gives
// two triangles when its four corners are valid (finite), the one triangle of its three valid
// corners when one is not, none otherwise. Faces are then dropped when an edge is too long for
// its depth or nearly parallel to the viewing ray (a shadow edge at a depth step).
//
// Faces are counter-clockwise seen from the sensor (their normals face it), in PCL's order: quad
// rows top to bottom, quads left to right, each quad's faces as PCL emits them.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "cloudforge/core/named_values.hpp"
#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/triangle_mesh.hpp"

namespace cloudforge {

// How each quad of the pixel grid is split (PCL's TriangulationType).
enum class OrganizedTriangulation {
  // The diagonal whose two corners differ less in depth (the shorter one in 3D up to the lateral
  // spread both diagonals share); a tie takes the right cut. PCL's TRIANGLE_ADAPTIVE_CUT.
  AdaptiveCut,
  LeftCut,   // always top-right to bottom-left (PCL's TRIANGLE_LEFT_CUT)
  RightCut,  // always top-left to bottom-right (PCL's TRIANGLE_RIGHT_CUT)
  // PCL's QUAD_MESH: a quad only with all four corners valid and none of its four sides
  // rejected, stored as its two right-cut triangles (so twice PCL's polygon count).
  Quads,
};
inline constexpr NamedValue<OrganizedTriangulation> kOrganizedTriangulationNames[] = {
    {OrganizedTriangulation::AdaptiveCut, "adaptive_cut"},
    {OrganizedTriangulation::LeftCut, "left_cut"},
    {OrganizedTriangulation::RightCut, "right_cut"},
    {OrganizedTriangulation::Quads, "quads"}};

struct OrganizedMeshOptions {
  OrganizedTriangulation triangulation = OrganizedTriangulation::AdaptiveCut;
  // Pixels between neighbouring mesh vertices along rows and columns, in [1, 65536]. (PCL's
  // setTrianglePixelSize(n) means a step of max(1, n - 1).)
  std::size_t pixel_step = 1;
  // Edge length limit a + b d + c d^2 (metres), d = the larger depth of the edge's two corners
  // (metres, z in the sensor frame): PCL's setMaxEdgeLength(a, b, c) with useDepthAsDistance.
  // Each coefficient finite and >= 0; all three 0 = no limit.
  double max_edge_length = 0;             // a, metres
  double max_edge_length_per_depth = 0;   // b, metres per metre of depth
  double max_edge_length_per_depth2 = 0;  // c, metres per square metre of depth
  // Degrees in [0, 90): a face is shadowed when one of its edges lies within this angle of the
  // viewing ray (the line from the sensor origin to the edge's first corner in face order, as
  // PCL's isShadowed). 0 = no shadow test. PCL's setAngleTolerance (its default: 12.5 degrees).
  double shadow_angle_deg = 15;
  // true: faces the edge-length or shadow limit rejects go to OrganizedMeshResult::shadowed
  // (PCL's storeShadowedFaces, which instead keeps them among the faces).
  bool store_shadowed = false;
  // true: vertex i is pixel i (every pixel, invalid and unused ones included, NaN where invalid),
  // as PCL's mesh. false: only the pixels some face (or stored shadowed face) uses, in pixel order.
  bool pixel_indices = false;
};

struct OrganizedMeshResult {
  // Vertices with the cloud's normals, colours and extra fields where it has them.
  TriangleMesh mesh;
  // store_shadowed: the rejected faces, indices into mesh.vertices, in the same order as faces.
  std::vector<Triangle> shadowed;
  std::vector<std::uint32_t> vertex_pixels;  // pixel (row * width + column) of each vertex
  std::size_t quads = 0;     // quads of the (stepped) pixel grid with at least three valid corners
  std::size_t too_long = 0;  // candidate faces with an edge over the length limit
  std::size_t at_grazing_angle = 0;  // candidate faces with an edge within the shadow angle
};

// Triangulates `organized` (height > 1, width * height points; NaN marks pixels without depth).
// The sensor origin and depth axis come from organized.sensor_pose, unless that pose puts most
// points behind the sensor while their raw z is in front (PCL's files with a VIEWPOINT half turn
// about x): then from identity, as the organized depth filters. Throws InvalidArgument for an
// unorganized or inconsistent cloud (naming what makes an organized one), options out of range, or
// a grid whose faces would not fit 32-bit indices. O(pixels), parallel over rows; the same faces
// whatever the thread count.
OrganizedMeshResult organized_fast_mesh(const PointCloud& organized,
                                        const OrganizedMeshOptions& options = {});

}  // namespace cloudforge
