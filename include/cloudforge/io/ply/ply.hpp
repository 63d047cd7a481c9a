#pragma once
// PLY (Stanford polygon) files: ascii, binary_little_endian, binary_big_endian; point clouds
// and meshes.
#include <cstddef>
#include <span>
#include <string>
#include <string_view>

#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/progress.hpp"
#include "cloudforge/core/triangle_mesh.hpp"
#include "cloudforge/io/format.hpp"

namespace cloudforge {

// True when the PLY header at `path` declares at least one face or triangle strip (only the
// header is read, at most 64 KiB); false for a cloud, or a file that cannot be read.
bool ply_declares_faces(const std::string& path);

// Vertex properties of any scalar type: x y z -> positions (converted to float); nx ny nz ->
// normals; red green blue (uchar, or float 0..1 scaled) -> colours, alpha -> extra "alpha";
// intensity / scalar_intensity -> intensity; every other scalar -> extra with its type. Faces from
// "vertex_indices" or "vertex_index" lists of any count/index type, polygons fan-triangulated;
// per-face "texcoord" lists -> triangle_uvs. Other elements are skipped. Throws IoError with the
// line (ascii/header) or byte offset (binary).
TriangleMesh read_ply_mesh(const std::string& path, FileDescription* description = nullptr,
                           const ReadOptions& options = {});
TriangleMesh parse_ply_mesh(std::span<const std::byte> bytes, std::string_view name,
                            FileDescription* description = nullptr,
                            const ReadOptions& options = {});
// The vertices as a cloud (faces, if any, are read and validated but dropped).
PointCloud read_ply_cloud(const std::string& path, FileDescription* description = nullptr,
                          const ReadOptions& options = {});
PointCloud parse_ply_cloud(std::span<const std::byte> bytes, std::string_view name,
                           FileDescription* description = nullptr, const ReadOptions& options = {});

struct PlyWriteOptions {
  Encoding encoding = Encoding::Binary;  // Ascii, Binary (little endian) or BinaryBigEndian
  std::string comment = "cloudforge";    // written as a comment line; empty for none
  Progress progress;
  bool force = false;  // replace a read-only target
  WriteNotes notes;    // told about 64-bit integer fields that had to keep a non-classic type
};

// Atomic writes: the target is replaced only after a complete write.
void write_ply(const std::string& path, const PointCloud& cloud,
               const PlyWriteOptions& options = {});
void write_ply(const std::string& path, const TriangleMesh& mesh,
               const PlyWriteOptions& options = {});

}  // namespace cloudforge
