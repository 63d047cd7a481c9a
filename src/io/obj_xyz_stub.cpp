// Placeholder until the OBJ and XYZ codecs land; replaced by obj.cpp / xyz.cpp.
#include "cloudforge/core/error.hpp"
#include "cloudforge/io/obj.hpp"
#include "cloudforge/io/xyz.hpp"
namespace cloudforge {
TriangleMesh read_obj(const std::string& p, FileDescription*, const Progress&) { throw IoError(p, "OBJ not yet"); }
TriangleMesh parse_obj(std::span<const std::byte>, std::string_view n, FileDescription*, const Progress&) { throw IoError(std::string(n), "OBJ not yet"); }
void write_obj(const std::string& p, const TriangleMesh&, const Progress&) { throw IoError(p, "OBJ not yet"); }
PointCloud read_xyz(const std::string& p, FileDescription*, const Progress&) { throw IoError(p, "XYZ not yet"); }
PointCloud parse_xyz(std::span<const std::byte>, std::string_view n, FileDescription*, const Progress&) { throw IoError(std::string(n), "XYZ not yet"); }
void write_xyz(const std::string& p, const PointCloud&, const Progress&) { throw IoError(p, "XYZ not yet"); }
}  // namespace cloudforge
