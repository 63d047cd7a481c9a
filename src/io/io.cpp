#include "cloudforge/io/io.hpp"

#include "cloudforge/core/error.hpp"
#include "cloudforge/io/obj.hpp"
#include "cloudforge/io/pcd.hpp"
#include "cloudforge/io/ply.hpp"
#include "cloudforge/io/xyz.hpp"

namespace cloudforge {

PointCloud read_point_cloud(const std::string& path, FileDescription* description,
                            const Progress& progress) {
  switch (detect_format(path)) {
    case FileFormat::Pcd: return read_pcd(path, description, progress);
    case FileFormat::Ply: return read_ply_cloud(path, description, progress);
    case FileFormat::Obj: return read_obj(path, description, progress).to_point_cloud();
    case FileFormat::Xyz: return read_xyz(path, description, progress);
  }
  throw IoError(path, "unsupported format");
}

TriangleMesh read_mesh(const std::string& path, FileDescription* description,
                       const Progress& progress) {
  switch (detect_format(path)) {
    case FileFormat::Ply: return read_ply_mesh(path, description, progress);
    case FileFormat::Obj: return read_obj(path, description, progress);
    case FileFormat::Pcd:
    case FileFormat::Xyz: break;
  }
  throw IoError(path, "this format holds points only; a mesh needs .ply or .obj");
}

void write_point_cloud(const std::string& path, const PointCloud& cloud,
                       const WriteOptions& options) {
  cloud.validate();
  const FileFormat format = format_from_extension(path);
  switch (format) {
    case FileFormat::Pcd:
      if (options.encoding == Encoding::BinaryBigEndian) {
        throw InvalidArgument("encoding", "PCD has no big-endian encoding");
      }
      return write_pcd(path, cloud, {.encoding = options.encoding, .progress = options.progress});
    case FileFormat::Ply:
      if (options.encoding == Encoding::Compressed) {
        throw InvalidArgument("encoding", "PLY has no compressed encoding");
      }
      return write_ply(path, cloud, {.encoding = options.encoding, .progress = options.progress});
    case FileFormat::Xyz:
      if (options.encoding == Encoding::Compressed || options.encoding == Encoding::BinaryBigEndian) {
        throw InvalidArgument("encoding", "XYZ text files are ascii only");
      }
      return write_xyz(path, cloud, options.progress);
    case FileFormat::Obj: {
      TriangleMesh mesh;
      mesh.vertices = cloud.points;
      mesh.vertex_normals = cloud.normals;
      mesh.vertex_colors = cloud.colors;
      return write_obj(path, mesh, options.progress);
    }
  }
}

void write_mesh(const std::string& path, const TriangleMesh& mesh, const WriteOptions& options) {
  mesh.validate();
  switch (format_from_extension(path)) {
    case FileFormat::Ply:
      if (options.encoding == Encoding::Compressed) {
        throw InvalidArgument("encoding", "PLY has no compressed encoding");
      }
      return write_ply(path, mesh, {.encoding = options.encoding, .progress = options.progress});
    case FileFormat::Obj:
      return write_obj(path, mesh, options.progress);
    case FileFormat::Pcd:
    case FileFormat::Xyz:
      return write_point_cloud(path, mesh.to_point_cloud(), options);
  }
}

}  // namespace cloudforge
