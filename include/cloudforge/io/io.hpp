#pragma once
// Format-independent reading and writing: the format comes from the extension, checked against
// the file's magic bytes.
#include <optional>
#include <string>

#include "cloudforge/core/image.hpp"
#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/progress.hpp"
#include "cloudforge/core/triangle_mesh.hpp"
#include "cloudforge/io/format.hpp"

namespace cloudforge {

// Any supported file as a cloud (a mesh gives its vertices).
PointCloud read_point_cloud(const std::string& path, FileDescription* description = nullptr,
                            const ReadOptions& options = {});
// A PLY, OBJ or glTF file as a mesh (a PLY without faces gives a mesh without triangles); throws
// IoError for formats that cannot hold a mesh.
TriangleMesh read_mesh(const std::string& path, FileDescription* description = nullptr,
                       const ReadOptions& options = {});
// True for the files read_mesh should read so no face is lost: an .obj, .gltf, .glb, or a .ply
// whose header declares faces (by extension; a PLY without faces is a cloud and keeps its global
// shift).
bool holds_mesh(const std::string& path);

struct WriteOptions {
  // Unset: the format's default (binary for PCD and PLY, text for OBJ and XYZ). Set: Ascii,
  // Binary, BinaryBigEndian (PLY) or Compressed (PCD); an encoding the target format cannot store
  // (binary OBJ, compressed PLY, ...) throws InvalidArgument naming `encoding`.
  std::optional<Encoding> encoding;
  Progress progress;
  bool force = false;  // replace a read-only target (its folder must be writable)
  WriteNotes notes;    // told what the target format cannot store (see write_point_cloud)
  // write_mesh: the mesh's texture image (not owned; 8-bit RGB, with triangle_uvs). OBJ writes
  // STEM.mtl and STEM.png beside the .obj; glTF embeds it as a PNG base colour; PLY, PCD and XYZ
  // cannot hold it (told to notes). Ignored by write_point_cloud.
  const Image* texture = nullptr;
};

// The encoding `format` stores for `encoding` (unset: its default); throws InvalidArgument
// naming `encoding` when the format cannot store it (binary OBJ/XYZ, compressed PLY, big-endian
// PCD). Writers call it first; a CLI can call it before reading anything.
Encoding check_encoding(FileFormat format, std::optional<Encoding> encoding);

// Why writing `path` would fail, checked before any work: it is a folder or not a regular file,
// it is read-only (and not `force`), or its existing folder is not writable. "" when none of
// these; a missing folder is the caller's to refuse or create.
std::string write_problem(const std::string& path, bool force = false);

// Writes atomically (see docs/FORMATS.md: the target's mode is kept, a symlink's target is
// written, a read-only target is refused unless `force`). What the format cannot store (OBJ:
// intensity, extra fields, NaN points; PLY/XYZ/OBJ: the organized layout and the sensor pose)
// is left out and told to `notes`. Throws IoError / InvalidArgument.
void write_point_cloud(const std::string& path, const PointCloud& cloud,
                       const WriteOptions& options = {});
// PLY, OBJ or glTF (.gltf JSON or .glb binary), textured when options.texture is set (OBJ and
// glTF); for a PCD or XYZ target the vertices are written as a cloud (the triangles are told to
// `notes`).
void write_mesh(const std::string& path, const TriangleMesh& mesh,
                const WriteOptions& options = {});

}  // namespace cloudforge
