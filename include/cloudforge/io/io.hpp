#pragma once
// Format-independent reading and writing: the format comes from the extension, checked against
// the file's magic bytes.
#include <string>

#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/progress.hpp"
#include "cloudforge/core/triangle_mesh.hpp"
#include "cloudforge/io/format.hpp"

namespace cloudforge {

// Any supported file as a cloud (a mesh gives its vertices).
PointCloud read_point_cloud(const std::string& path, FileDescription* description = nullptr,
                            const Progress& progress = {});
// A PLY or OBJ file as a mesh (a PLY without faces gives a mesh without triangles); throws IoError
// for formats that cannot hold a mesh.
TriangleMesh read_mesh(const std::string& path, FileDescription* description = nullptr,
                       const Progress& progress = {});

struct WriteOptions {
  // Ascii, Binary, BinaryBigEndian (PLY) or Compressed (PCD); formats without the requested
  // encoding throw InvalidArgument. Text formats (OBJ, XYZ) ignore Binary, the default.
  Encoding encoding = Encoding::Binary;
  Progress progress;
};

void write_point_cloud(const std::string& path, const PointCloud& cloud,
                       const WriteOptions& options = {});
// PLY or OBJ; for a PCD or XYZ target the vertices are written as a cloud.
void write_mesh(const std::string& path, const TriangleMesh& mesh, const WriteOptions& options = {});

}  // namespace cloudforge
