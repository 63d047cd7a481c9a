// Placeholder until the PCD codec lands.
#include "cloudforge/core/error.hpp"
#include "cloudforge/io/pcd.hpp"
namespace cloudforge {
PointCloud read_pcd(const std::string& p, FileDescription*, const Progress&) { throw IoError(p, "PCD not yet"); }
PointCloud parse_pcd(std::span<const std::byte>, std::string_view n, FileDescription*, const Progress&) { throw IoError(std::string(n), "PCD not yet"); }
void write_pcd(const std::string& p, const PointCloud&, const PcdWriteOptions&) { throw IoError(p, "PCD not yet"); }
}  // namespace cloudforge
