#pragma once
// glTF 2.0 meshes and point clouds: .glb (binary container) and .gltf (JSON with the buffer
// embedded as base64), through tinygltf.
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/progress.hpp"
#include "cloudforge/core/triangle_mesh.hpp"
#include "cloudforge/io/format.hpp"

namespace cloudforge {

// An encoded image file (PNG or JPEG) as stored in or beside a glTF file; never decoded.
struct GltfTexture {
  std::string mime_type;         // "image/png" or "image/jpeg"
  std::vector<std::byte> bytes;  // the image file's bytes
  bool operator==(const GltfTexture&) const = default;
};

// Reads a .png or .jpg/.jpeg file for GltfWriteOptions::texture; the type comes from the magic
// bytes. Throws IoError for another kind of file.
GltfTexture read_texture_file(const std::string& path);

// A mesh read from glTF with the base-colour image of its first textured primitive.
struct GltfMesh {
  TriangleMesh mesh;
  std::optional<GltfTexture> texture;
};

// Every primitive of every mesh in the default scene (scene 0 when none is named; every mesh
// once when the file has no scene) with node transforms applied in double (normals by the
// inverse transpose, winding reversed under a mirroring transform), merged into one mesh.
// - Modes: TRIANGLES, TRIANGLE_STRIP and TRIANGLE_FAN give triangles (strip and fan triangles
//   that repeat a vertex are dropped); POINTS gives vertices only; LINES* primitives are skipped.
// - POSITION, NORMAL, COLOR_0 (alpha dropped), TEXCOORD_0 (v flipped back: glTF's origin is
//   the image's top left, ours the bottom left, as in OBJ and PLY) and "_NAME" attributes
//   (extra field NAME, its type kept) of any component type, normalized ones scaled; sparse
//   accessors. An array is kept only when every primitive has it (the same type, for extras).
// - Vertices our writer split for their UVs ("_CLOUDFORGE_VERTEX") are merged back, so a mesh
//   we wrote reads back identical (UVs exactly when 1 - v is exact, e.g. multiples of 2^-24).
// - Buffers and images in files beside the .gltf are read only from its folder (a relative
//   URI without "..", a regular file); data URIs and GLB chunks always. Images are not decoded.
// - Every accessor, buffer view, index and node is checked before use: anything out of range
//   throws IoError naming the file and what was wrong. Reading more elements than 64 per byte
//   of the file (instancing bombs) is refused.
GltfMesh read_gltf(const std::string& path, FileDescription* description = nullptr,
                   const ReadOptions& options = {});
GltfMesh parse_gltf(std::span<const std::byte> bytes, std::string_view name,
                    FileDescription* description = nullptr, const ReadOptions& options = {});
// The vertices of every primitive as a cloud; "_intensity" (float) becomes intensity and a
// single pure translation of the whole scene the cloud's origin (the writer's global shift).
PointCloud read_gltf_cloud(const std::string& path, FileDescription* description = nullptr,
                           const ReadOptions& options = {});
PointCloud parse_gltf_cloud(std::span<const std::byte> bytes, std::string_view name,
                            FileDescription* description = nullptr,
                            const ReadOptions& options = {});

struct GltfWriteOptions {
  // Unset: from the extension (.glb binary, .gltf text). Binary or Ascii, else InvalidArgument.
  std::optional<Encoding> encoding;
  Progress progress;
  bool force = false;  // replace a read-only target
  WriteNotes notes;    // told about fields glTF cannot store and are left out or converted
  // The base-colour image, embedded (GLB: a buffer view; .gltf: the same, in the base64 buffer).
  // Needs triangle_uvs; a mesh without them is written untextured (told to notes).
  std::optional<GltfTexture> texture;
};

// Positions (float, min/max), NORMAL, COLOR_0 (normalized unsigned bytes), TEXCOORD_0 (vertices
// split where the corners of one vertex disagree; identical (vertex, uv) pairs shared),
// indices (uint16 when they fit, else uint32) and vertex_extra as "_NAME" attributes (int8,
// uint8, int16, uint16, uint32, float32 kept; other types as float32, told to notes; 1 to 4
// values per vertex). A mesh without triangles is a POINTS primitive. Validates the mesh first;
// a non-finite vertex throws InvalidArgument ("vertices"). Atomic.
void write_gltf(const std::string& path, const TriangleMesh& mesh,
                const GltfWriteOptions& options = {});
// A POINTS primitive; NaN points are left out (told to notes), intensity is "_intensity", the
// origin (global shift) the node's translation.
void write_gltf(const std::string& path, const PointCloud& cloud,
                const GltfWriteOptions& options = {});

}  // namespace cloudforge
