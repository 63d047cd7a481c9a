#pragma once
// The PLY vertex column plan (which array each scalar vertex property fills) and the column
// decoders that fill the vertex arrays from packed rows (internal to io/).
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cloudforge/core/attributes.hpp"
#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/progress.hpp"
#include "cloudforge/core/scalar_type.hpp"
#include "io/ply/ply_header.hpp"

namespace cloudforge::io::detail::ply {

// Meshes have no intensity array, so there intensity stays an extra with its own type.
enum class ReadTarget : std::uint8_t { Cloud, Mesh };

// ---------------------------------------------------------------------------------------------
// Vertex column plan: which array each scalar vertex property fills.

enum class Slot : std::uint8_t { Point, Normal, Color, Alpha, Intensity, Extra };

struct VertexColumn {
  Slot slot = Slot::Extra;
  std::size_t lane = 0;  // x/y/z or r/g/b index, or the component of an extra
  ScalarType type = ScalarType::Float32;
  std::size_t offset = 0;  // byte offset in a packed row of the element's scalars
  std::string extra_name;  // Slot::Alpha and Slot::Extra
};

struct ExtraSpec {
  std::string name;
  ScalarType type = ScalarType::Float32;
  std::size_t count = 1;
};

struct VertexLayout {
  std::vector<VertexColumn> columns;
  std::vector<ExtraSpec> extras;  // in file order
  bool normals = false;
  bool colors = false;
  bool intensity = false;
  std::size_t stride = 0;  // bytes per packed scalar row
};

// The plan for a vertex element; nullopt when the element lacks scalar x, y and z.
std::optional<VertexLayout> build_vertex_layout(const PlyElement& element, ReadTarget target);

// ---------------------------------------------------------------------------------------------
// Vertex arrays and the column decoders that fill them.

struct VertexArrays {
  std::vector<Eigen::Vector3f> points;
  std::vector<Eigen::Vector3f> normals;
  std::vector<Rgb8> colors;
  std::vector<float> intensity;
  AttributeMap extra;
  // x y z as double, filled besides `points` when a coordinate property is wider than float
  // (double, 32/64-bit integers), for the global shift.
  std::vector<Eigen::Vector3d> wide_points;
};

enum class DecodeKind : std::uint8_t { Float, Double, Color8, Raw };

// One column bound to its destination: value i goes to dst + i * dst_step.
struct BoundColumn {
  DecodeKind kind = DecodeKind::Raw;
  ScalarType type = ScalarType::Float32;
  std::size_t offset = 0;
  std::byte* dst = nullptr;
  std::size_t dst_step = 0;
};

// Three consecutive little-endian-compatible floats copied as one 12-byte block per row.
struct BoundTriple {
  std::size_t offset = 0;
  std::byte* dst = nullptr;
};

struct BoundLayout {
  std::vector<BoundColumn> columns;
  std::vector<BoundTriple> triples;
};

// Allocates the arrays `layout` fills, `n` values each.
void allocate(const VertexLayout& layout, std::size_t n, VertexArrays& out);

// Binds each column of `layout` to its place in `out` (allocated); float triples are copied as
// blocks unless the bytes need swapping.
BoundLayout bind(const VertexLayout& layout, VertexArrays& out, bool swap);

// The global shift (docs/FORMATS.md): when `wide_points` holds a coordinate beyond the threshold,
// rewrites `points` relative to the returned origin; otherwise leaves them. Frees wide_points.
Eigen::Vector3d shift_points(VertexArrays& arrays);

// Decodes `count` packed rows of `stride` bytes into the bound arrays, in parallel.
void decode_rows(const std::byte* rows, std::size_t stride, std::size_t count, bool swap,
                 const BoundLayout& bound, const Progress& progress);

}  // namespace cloudforge::io::detail::ply
