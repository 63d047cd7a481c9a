#include "cloudforge/io/split_write.hpp"

#include <algorithm>
#include <filesystem>
#include <map>

#include "cloudforge/core/error.hpp"

namespace cloudforge {
namespace {

bool is_integer(ScalarType t) {
  return t != ScalarType::Float32 && t != ScalarType::Float64;
}

// Files beside `path` named STEM_N.EXT (N decimal digits) whose N is not among `labels`.
std::vector<std::string> stale_parts(const std::string& path,
                                     const std::vector<std::int64_t>& labels) {
  const std::filesystem::path p(path);
  const std::string stem = p.stem().string() + "_", ext = p.extension().string();
  const std::filesystem::path dir = p.has_parent_path() ? p.parent_path() : ".";
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.size() <= stem.size() + ext.size() || name.rfind(stem, 0) != 0 ||
        name.compare(name.size() - ext.size(), ext.size(), ext) != 0) {
      continue;
    }
    const std::string digits = name.substr(stem.size(), name.size() - stem.size() - ext.size());
    if (digits.size() > 18 || digits.find_first_not_of("0123456789") != std::string::npos) continue;
    if (!std::binary_search(labels.begin(), labels.end(), std::stoll(digits))) {
      out.push_back(entry.path().string());
    }
  }
  std::sort(out.begin(), out.end());
  return out;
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
    std::string fields;
    for (const auto& e : cloud.extra) fields += (fields.empty() ? "" : ", ") + e.name;
    throw InvalidArgument(std::string(field),
                          a == nullptr ? "no such field (the cloud has: " +
                                             (fields.empty() ? std::string("none") : fields) + ")"
                                       : "must be an integer field of one component (such as "
                                         "cluster_id) to split by");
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
  out.stale = stale_parts(path, out.labels);
  return out;
}

}  // namespace cloudforge
