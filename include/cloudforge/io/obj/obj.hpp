#pragma once
// Wavefront OBJ meshes: v (with optional r g b), vn, vt, f with polygons (fan-triangulated),
// negative (relative) indices; o/g/s/usemtl/mtllib/l/p lines are ignored.
#include <span>
#include <string>
#include <string_view>

#include "cloudforge/core/image.hpp"
#include "cloudforge/core/progress.hpp"
#include "cloudforge/core/triangle_mesh.hpp"
#include "cloudforge/io/format.hpp"

namespace cloudforge {

// Vertices keep the file's v order; a vertex's normal is the vn its face corners reference (the
// last one wins when corners disagree); vt go to triangle_uvs per corner. Throws IoError with the
// line number.
// - vertex_normals: empty when no corner references a vn, except that a file with as many vn as v
//   lines and no vn references (a point-only OBJ) pairs them in order; otherwise NaN for vertices
//   no corner references.
// - triangle_uvs: empty when no corner references a vt; otherwise corners without one get NaN.
// - vertex_colors (v x y z r g b): kept only when every v line has them, else dropped; values are
//   0..1 floats (rounded to bytes), or 0..255 when any value in the file exceeds 1.
// - Face indices refer to elements defined above the face; index 0, an index out of range, a
//   negative index reaching before the first element and a face with fewer than 3 corners are
//   errors. '#' starts a comment anywhere; a line ending in '\' continues on the next one. An
//   empty file, or one of only OBJ statements (mtllib, o, g ...), is an empty mesh; a file with
//   no v or f and a line that is no OBJ statement is an error citing that line (not an OBJ).
//   Cost: one pass, O(file size).
TriangleMesh read_obj(const std::string& path, FileDescription* description = nullptr,
                      const ReadOptions& options = {});
TriangleMesh parse_obj(std::span<const std::byte> bytes, std::string_view name,
                       FileDescription* description = nullptr, const ReadOptions& options = {});

struct ObjWriteOptions {
  Progress progress;
  bool force = false;  // replace a read-only target
  WriteNotes notes;    // told about vertices left out (NaN vertices no face uses)
  // Added to every vertex in double (a shifted cloud's origin, docs/FORMATS.md); metres.
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  // A diffuse texture (not owned; 8- or 16-bit grey, RGB or RGBA): also writes STEM.mtl and
  // STEM.png beside the .obj (STEM: the .obj's file name without its extension), which names
  // them by relative file name (`mtllib STEM.mtl`, `usemtl <material_name>`, `map_Kd STEM.png`).
  // UVs follow triangle_uvs (origin bottom left, v up), which the mesh must have.
  const Image* texture = nullptr;
  std::string_view material_name = "textured";  // letters, digits, '_', '-', '.'
};

// Writes v (with colours when present, as c / 255 floats), vn per vertex, vt per corner and
// f v/vt/vn, floats in shortest round-trip form, so read_obj gives back an identical mesh when
// every vertex with a normal is used by a face. Validates the mesh first. Never writes a NaN
// vertex: one a face uses throws InvalidArgument, others are left out (renumbered, told to
// `notes`). Atomic; with a texture the three files are complete before any is renamed into place,
// the .obj last (a failure leaves none of them half-written). Throws InvalidArgument for a
// texture without triangle_uvs ("texture") or a bad material_name.
void write_obj(const std::string& path, const TriangleMesh& mesh,
               const ObjWriteOptions& options = {});

}  // namespace cloudforge
