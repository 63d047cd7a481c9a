#include "segment_split.hpp"

#include <filesystem>

#include "cloudforge/core/error.hpp"
#include "cloudforge/io/io.hpp"
#include "cloudforge/io/split_write.hpp"

namespace cloudforge::cli {

void check_split_folder(const std::string& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) {
    throw Error("--split " + dir + ": no such folder (create it first)");
  }
}

std::size_t write_segments(const std::string& output, const std::string& dir) {
  const PointCloud cloud = read_point_cloud(output);
  const char* field = cloud.extra.contains("segment_id") ? "segment_id" : "cluster_id";
  if (!cloud.extra.contains(field)) {
    throw Error("--split: " + output + " has no segment_id or cluster_id field");
  }
  const std::filesystem::path named_in_dir =
      std::filesystem::path(dir) / std::filesystem::path(output).filename();
  return write_point_cloud_split(named_in_dir.string(), cloud, field).files.size();
}

}  // namespace cloudforge::cli
