#include "pipeline/run_store.hpp"

#include <cstring>
#include <fstream>

#include "cloudforge/core/content_hash.hpp"
#include "cloudforge/core/error.hpp"
#include "cloudforge/io/file_pattern.hpp"
#include "cloudforge/io/pcd/pcd.hpp"
#include "cloudforge/io/ply/ply.hpp"

namespace cloudforge::pipeline::detail {
namespace {

constexpr std::uint64_t kFnvOffset = 0xcbf29ce484222325ull;
constexpr std::uint64_t kMultiplier = 0x9e3779b97f4a7c15ull;  // odd, bits well spread
constexpr const char* kFormatVersion = "cloudforge-run-2";

// One step per 8-byte word: the multiply carries low bits up, the shift carries high bits down
// (with the multiply alone, two words differing only in their top bit, e.g. two floats' signs,
// hashed the same).
inline std::uint64_t mix(std::uint64_t h, std::uint64_t w) {
  h = (h ^ w) * kMultiplier;
  return h ^ (h >> 31);
}

std::uint64_t fnv(std::uint64_t h, const void* data, std::size_t size) {
  const auto* p = static_cast<const unsigned char*>(data);
  std::size_t i = 0;
  for (; i + 8 <= size; i += 8) {
    std::uint64_t w;
    std::memcpy(&w, p + i, 8);
    h = mix(h, w);
  }
  for (; i < size; ++i) h = mix(h, p[i]);
  return h;
}

std::uint64_t fnv(std::uint64_t h, const std::string& s) {
  return fnv(h, s.data(), s.size() + 1);
}

// A file-name-safe version of a tag.
std::string safe(const std::string& tag) {
  std::string s;
  for (char c : tag)
    s += std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' ? c : '_';
  return s;
}

std::int64_t mtime_of(const std::filesystem::path& file) {
  return static_cast<std::int64_t>(
      std::filesystem::last_write_time(file).time_since_epoch().count());
}

// The files a stage reads, as file_checks.cpp finds them: its path parameters (but a writer's
// filename) and the matches of its input patterns (none when nothing matches: the stage's own
// error then says so when it runs).
std::vector<std::string> files_read(const StageNode& node) {
  std::vector<std::string> files;
  const nlohmann::json& values = node.params.json();
  auto text_of = [&values](const std::string& name) {
    const auto it = values.find(name);
    return it != values.end() && it->is_string() ? it->get<std::string>() : std::string();
  };
  for (const ParamSpec& spec : node.definition->params) {
    const bool written = node.definition->kind == StageKind::Writer && spec.name == "filename";
    if (spec.type == ParamType::Path && !written && !text_of(spec.name).empty())
      files.push_back(text_of(spec.name));
  }
  for (const std::string& param : node.definition->input_patterns) {
    if (text_of(param).empty()) continue;
    try {
      for (std::string& f : match_files(text_of(param))) files.push_back(std::move(f));
    } catch (const Error&) {
    }
  }
  return files;
}

}  // namespace

std::uint64_t hash_file(const std::string& path) {
  return hash_file_content(path);
}

std::uint64_t hash_stage(const StageNode& node, const std::vector<std::uint64_t>& input_hashes,
                         const std::string& tool_id) {
  std::uint64_t h = fnv(kFnvOffset, kFormatVersion);
  h = fnv(h, tool_id);  // another build may compute another result
  h = fnv(h, node.definition->name);
  h = fnv(h, node.params.json().dump());  // object keys are sorted: a canonical text
  for (std::uint64_t in : input_hashes) h = fnv(h, &in, sizeof(in));
  // The content of every file the stage reads: a reader's file, a pose file, frame patterns.
  for (const std::string& file : files_read(node)) {
    h = fnv(h, file);
    std::error_code ec;
    const std::uint64_t content =
        std::filesystem::is_regular_file(file, ec) ? hash_file(file) : kFnvOffset;
    h = fnv(h, &content, sizeof(content));
  }
  return h;
}

RunStore::RunStore(std::filesystem::path workdir) : root_(std::move(workdir)) {
  std::error_code ec;
  for (const char* sub : {"stages", "previews"}) {
    // The folder's own files are written blindly: a link planted here would send them elsewhere.
    if (std::filesystem::is_symlink(std::filesystem::symlink_status(root_ / sub, ec))) {
      throw IoError((root_ / sub).string(),
                    "is a symbolic link: a run folder's own folders "
                    "must be real folders");
    }
    std::filesystem::create_directories(root_ / sub, ec);
    if (ec) throw IoError((root_ / sub).string(), "cannot create the run folder: " + ec.message());
  }
}

std::string own_file(const std::filesystem::path& path) {
  std::error_code ec;
  std::filesystem::remove(path, ec);  // a link is removed, never written through (the writers
  return path.string();               // follow links to keep a user's link to their output)
}

std::string key_text(std::uint64_t key) {
  char buf[17];
  std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(key));
  return buf;
}

std::optional<std::uint64_t> key_of_file(const std::filesystem::path& file) {
  const std::filesystem::path stem = file.stem();
  std::string text = stem.has_extension() ? stem.extension().string().substr(1) : stem.string();
  if (text.size() != 16 || text.find_first_not_of("0123456789abcdef") != std::string::npos) {
    return std::nullopt;
  }
  return std::stoull(text, nullptr, 16);
}

std::filesystem::path RunStore::output_path(const StageNode& node, std::uint64_t hash,
                                            const Data* data) const {
  const bool mesh = data ? data->mesh != nullptr : node.output == kMesh;
  return root_ / "stages" / (key_text(hash) + (mesh ? ".ply" : ".pcd"));
}

std::optional<Data> RunStore::load(const StageNode& node, std::uint64_t hash) const {
  const auto path = output_path(node, hash, nullptr);
  if (!std::filesystem::exists(path)) return std::nullopt;
  if (node.output == kMesh) return Data::of(read_ply_mesh(path.string()));
  return Data::of(read_pcd(path.string()));
}

void RunStore::save(std::uint64_t hash, const Data& data) const {
  const auto path = own_file(root_ / "stages" / (key_text(hash) + (data.mesh ? ".ply" : ".pcd")));
  if (data.mesh)
    write_ply(path, *data.mesh);
  else
    write_pcd(path, *data.cloud, {.encoding = Encoding::Binary});
}

bool RunStore::writer_done(const StageNode& node, std::uint64_t hash) const {
  std::ifstream in(root_ / "stages" / (key_text(hash) + ".done"));
  if (!in) return false;
  const nlohmann::json marker = nlohmann::json::parse(in, nullptr, false);
  const std::string file = node.params.text("filename");
  std::error_code ec;
  if (!marker.is_object() || !std::filesystem::is_regular_file(file, ec)) return false;
  if (marker.value("size", std::uintmax_t{0}) != std::filesystem::file_size(file, ec) || ec) {
    return false;
  }
  // Same size and time: untouched; another time: the same bytes still count as what it wrote.
  if (marker.value("mtime", std::int64_t{0}) == mtime_of(file)) return true;
  try {
    return marker.value("content", std::uint64_t{0}) == hash_file(file);
  } catch (const Error&) {
    return false;  // unreadable now: write it again
  }
}

void RunStore::mark_writer_done(const StageNode& node, std::uint64_t hash) const {
  const std::string file = node.params.text("filename");
  const nlohmann::json marker = {{"filename", file},
                                 {"size", std::filesystem::file_size(file)},
                                 {"mtime", mtime_of(file)},
                                 {"content", hash_file(file)}};
  std::ofstream(own_file(root_ / "stages" / (key_text(hash) + ".done"))) << marker.dump() << "\n";
}

std::string RunStore::write_preview(const StageNode& node, std::uint64_t hash, const Data& data,
                                    std::size_t max_points) const {
  const std::string path =
      own_file(root_ / "previews" / (safe(node.tag) + "." + key_text(hash) + ".ply"));
  if (data.mesh && data.mesh->vertices.size() <= max_points) {
    write_ply(path, *data.mesh);
    return path;
  }
  PointCloud vertices;
  if (data.mesh) vertices = data.mesh->to_point_cloud();
  const PointCloud& full = data.mesh ? vertices : *data.cloud;
  // Every k-th finite point, positions and colours only: small and quick for the viewer.
  std::vector<std::size_t> keep;
  const std::size_t step = std::max<std::size_t>(
      1, (full.size() + max_points - 1) / std::max<std::size_t>(max_points, 1));
  for (std::size_t i = 0; i < full.size(); i += step) {
    if (full.points[i].allFinite()) keep.push_back(i);
  }
  PointCloud preview;
  preview.origin = full.origin;  // previews keep true coordinates (global shift)
  for (std::size_t i : keep) preview.points.push_back(full.points[i]);
  if (full.has_colors()) {
    for (std::size_t i : keep) preview.colors.push_back(full.colors[i]);
  }
  preview.set_unorganized();
  write_ply(path, preview);
  return path;
}

void RunStore::save_report(std::uint64_t hash, const nlohmann::json& report) const {
  std::ofstream(own_file(root_ / "stages" / (key_text(hash) + ".json"))) << report.dump() << "\n";
}

std::optional<nlohmann::json> RunStore::load_report(std::uint64_t hash) const {
  std::ifstream in(root_ / "stages" / (key_text(hash) + ".json"));
  if (!in) return std::nullopt;
  nlohmann::json report = nlohmann::json::parse(in, nullptr, false);
  if (report.is_discarded() || !report.is_object()) return std::nullopt;
  return report;
}

}  // namespace cloudforge::pipeline::detail
