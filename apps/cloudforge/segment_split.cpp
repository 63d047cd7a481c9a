#include "segment_split.hpp"

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <map>
#include <vector>

#include "cloudforge/core/error.hpp"
#include "cloudforge/io/io.hpp"

namespace cloudforge::cli {

void check_split_folder(const std::string& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) {
    throw Error("--split " + dir + ": no such folder (create it first)");
  }
}

std::size_t write_segments(const std::string& output, const std::string& dir) {
  const PointCloud cloud = read_point_cloud(output);
  const Attribute* labels = cloud.extra.find("segment_id");
  if (labels == nullptr) labels = cloud.extra.find("cluster_id");
  if (labels == nullptr || labels->type != ScalarType::Int32 || labels->count != 1) {
    throw Error("--split: " + output + " has no int32 segment_id or cluster_id field");
  }
  std::vector<std::int32_t> label(cloud.size());
  std::memcpy(label.data(), labels->bytes.data(), label.size() * sizeof(std::int32_t));
  std::map<std::int32_t, std::vector<std::size_t>> members;
  for (std::size_t i = 0; i < label.size(); ++i) {
    if (label[i] >= 0) members[label[i]].push_back(i);
  }
  const std::filesystem::path out(output);
  for (const auto& [id, indices] : members) {
    const std::filesystem::path file =
        std::filesystem::path(dir) /
        (out.stem().string() + "_" + std::to_string(id) + out.extension().string());
    write_point_cloud(file.string(), cloud.select(indices));
  }
  return members.size();
}

}  // namespace cloudforge::cli
