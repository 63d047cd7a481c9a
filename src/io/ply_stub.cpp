// Placeholder until the PLY codec lands; replaced by ply_reader.cpp / ply_writer.cpp.
#include "cloudforge/core/error.hpp"
#include "cloudforge/io/ply.hpp"
namespace cloudforge {
TriangleMesh read_ply_mesh(const std::string& p, FileDescription*, const Progress&) { throw IoError(p, "PLY not yet"); }
TriangleMesh parse_ply_mesh(std::span<const std::byte>, std::string_view n, FileDescription*, const Progress&) { throw IoError(std::string(n), "PLY not yet"); }
PointCloud read_ply_cloud(const std::string& p, FileDescription*, const Progress&) { throw IoError(p, "PLY not yet"); }
PointCloud parse_ply_cloud(std::span<const std::byte>, std::string_view n, FileDescription*, const Progress&) { throw IoError(std::string(n), "PLY not yet"); }
void write_ply(const std::string& p, const PointCloud&, const PlyWriteOptions&) { throw IoError(p, "PLY not yet"); }
void write_ply(const std::string& p, const TriangleMesh&, const PlyWriteOptions&) { throw IoError(p, "PLY not yet"); }
}  // namespace cloudforge
