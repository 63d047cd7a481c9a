#include "cloudforge/io/split_write.hpp"

#include <filesystem>
#include <map>

#include "cloudforge/core/error.hpp"

namespace cloudforge {
namespace {

bool is_integer(ScalarType t) {
  return t != ScalarType::Float32 && t != ScalarType::Float64;
}

}  // namespace

std::string split_file_name(const std::string& path, std::int64_t label) {
  const std::filesystem::path p(path);
  const std::string name = p.stem().string() + "_" + std::to_string(label) + p.extension().string();
  return (p.parent_path() / name).string();
}

SplitWriteResult write_point_cloud_split(const std::string& path, const PointCloud& cloud,
                                         std::string_view field, const WriteOptions& options) {
  const Attribute* a = cloud.extra.find(field);
  if (a == nullptr || a->count != 1 || !is_integer(a->type)) {
    throw InvalidArgument(std::string(field),
                          "must name an integer field of one component (such as cluster_id)");
  }
  std::map<std::int64_t, std::vector<std::size_t>> members;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const auto label = static_cast<std::int64_t>(a->get(i));
    if (label >= 0) members[label].push_back(i);
  }
  SplitWriteResult out;
  try {
    for (const auto& [label, indices] : members) {
      const std::string file = split_file_name(path, label);
      write_point_cloud(file, cloud.select(indices), options);
      out.labels.push_back(label);
      out.files.push_back(file);
    }
  } catch (...) {
    std::error_code ec;
    for (const std::string& f : out.files) std::filesystem::remove(f, ec);
    throw;
  }
  return out;
}

}  // namespace cloudforge
