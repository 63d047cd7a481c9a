#pragma once
// Wavefront OBJ meshes: v (with optional r g b), vn, vt, f with polygons (fan-triangulated),
// negative (relative) indices; o/g/s/usemtl/mtllib/l/p lines are ignored.
#include <span>
#include <string>
#include <string_view>

#include "cloudforge/core/progress.hpp"
#include "cloudforge/core/triangle_mesh.hpp"
#include "cloudforge/io/format.hpp"

namespace cloudforge {

// Vertices keep the file's v order; a vertex's normal is the vn its face corners reference (the
// last one wins when corners disagree); vt go to triangle_uvs per corner. Throws IoError with the
// line number.
TriangleMesh read_obj(const std::string& path, FileDescription* description = nullptr,
                      const Progress& progress = {});
TriangleMesh parse_obj(std::span<const std::byte> bytes, std::string_view name,
                       FileDescription* description = nullptr, const Progress& progress = {});

// Writes v (with colours when present), vn per vertex, vt per corner and f v/vt/vn. Atomic.
void write_obj(const std::string& path, const TriangleMesh& mesh, const Progress& progress = {});

}  // namespace cloudforge
