#include "pipeline/run_store.hpp"

#include <cstring>
#include <fstream>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/io/pcd/pcd.hpp"
#include "cloudforge/io/ply/ply.hpp"

namespace cloudforge::pipeline::detail {
namespace {

constexpr std::uint64_t kFnvOffset = 0xcbf29ce484222325ull, kFnvPrime = 0x100000001b3ull;
constexpr const char* kFormatVersion = "cloudforge-run-1";

std::uint64_t fnv(std::uint64_t h, const void* data, std::size_t size) {
  const auto* p = static_cast<const unsigned char*>(data);
  std::size_t i = 0;
  for (; i + 8 <= size; i += 8) {
    std::uint64_t w;
    std::memcpy(&w, p + i, 8);
    h = (h ^ w) * kFnvPrime;
  }
  for (; i < size; ++i) h = (h ^ p[i]) * kFnvPrime;
  return h;
}

std::uint64_t fnv(std::uint64_t h, const std::string& s) {
  return fnv(h, s.data(), s.size() + 1);
}

std::string hex(std::uint64_t h) {
  char buf[17];
  std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

// A file-name-safe version of a tag.
std::string safe(const std::string& tag) {
  std::string s;
  for (char c : tag)
    s += std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' ? c : '_';
  return s;
}

std::string stem(const StageNode& node, std::size_t index) {
  char buf[16];
  std::snprintf(buf, sizeof(buf), "%02zu-", index);
  return buf + safe(node.tag);
}

}  // namespace

std::uint64_t hash_file(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw IoError(path, "cannot open to hash it");
  struct stat st {};
  ::fstat(fd, &st);
  const auto size = static_cast<std::size_t>(st.st_size);
  std::uint64_t h = fnv(kFnvOffset, &size, sizeof(size));
  if (size > 0) {
    void* p = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE, fd, 0);
    if (p == MAP_FAILED) {
      ::close(fd);
      throw IoError(path, "cannot map to hash it");
    }
    h = fnv(h, p, size);
    ::munmap(p, size);
  }
  ::close(fd);
  return h;
}

std::uint64_t hash_stage(const StageNode& node, const std::vector<std::uint64_t>& input_hashes) {
  std::uint64_t h = fnv(kFnvOffset, kFormatVersion);
  h = fnv(h, node.definition->name);
  h = fnv(h, node.params.json().dump());  // object keys are sorted: a canonical text
  for (std::uint64_t in : input_hashes) h = fnv(h, &in, sizeof(in));
  if (node.definition->kind == StageKind::Reader && node.params.has("filename")) {
    const std::uint64_t content = hash_file(node.params.text("filename"));
    h = fnv(h, &content, sizeof(content));
  }
  return h;
}

RunStore::RunStore(std::filesystem::path workdir) : root_(std::move(workdir)) {
  std::error_code ec;
  for (const char* sub : {"stages", "previews"}) {
    std::filesystem::create_directories(root_ / sub, ec);
    if (ec) throw IoError((root_ / sub).string(), "cannot create the run folder: " + ec.message());
  }
}

std::filesystem::path RunStore::output_path(const StageNode& node, std::size_t index,
                                            std::uint64_t hash, const Data* data) const {
  const bool mesh = data ? data->mesh != nullptr : node.output == kMesh;
  return root_ / "stages" / (stem(node, index) + "." + hex(hash) + (mesh ? ".ply" : ".pcd"));
}

std::optional<Data> RunStore::load(const StageNode& node, std::size_t index,
                                   std::uint64_t hash) const {
  const auto path = output_path(node, index, hash, nullptr);
  if (!std::filesystem::exists(path)) return std::nullopt;
  if (node.output == kMesh) return Data::of(read_ply_mesh(path.string()));
  return Data::of(read_pcd(path.string()));
}

void RunStore::save(const StageNode& node, std::size_t index, std::uint64_t hash,
                    const Data& data) const {
  const auto path = output_path(node, index, hash, &data).string();
  if (data.mesh)
    write_ply(path, *data.mesh);
  else
    write_pcd(path, *data.cloud, {.encoding = Encoding::Binary});
}

bool RunStore::writer_done(const StageNode& node, std::size_t index, std::uint64_t hash) const {
  return std::filesystem::exists(root_ / "stages" /
                                 (stem(node, index) + "." + hex(hash) + ".done")) &&
         std::filesystem::exists(node.params.text("filename"));
}

void RunStore::mark_writer_done(const StageNode& node, std::size_t index,
                                std::uint64_t hash) const {
  std::ofstream(root_ / "stages" / (stem(node, index) + "." + hex(hash) + ".done"))
      << node.params.text("filename") << "\n";
}

std::string RunStore::write_preview(const StageNode& node, std::size_t index, const Data& data,
                                    std::size_t max_points) const {
  const std::string path = (root_ / "previews" / (stem(node, index) + ".ply")).string();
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

void RunStore::save_report(const StageNode& node, std::size_t index, std::uint64_t hash,
                           const nlohmann::json& report) const {
  std::ofstream(root_ / "stages" / (stem(node, index) + "." + hex(hash) + ".json"))
      << report.dump() << "\n";
}

std::optional<nlohmann::json> RunStore::load_report(const StageNode& node, std::size_t index,
                                                    std::uint64_t hash) const {
  std::ifstream in(root_ / "stages" / (stem(node, index) + "." + hex(hash) + ".json"));
  if (!in) return std::nullopt;
  nlohmann::json report = nlohmann::json::parse(in, nullptr, false);
  if (report.is_discarded() || !report.is_object()) return std::nullopt;
  return report;
}

void RunStore::drop_outputs() const {
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(root_ / "stages", ec)) {
    const auto ext = entry.path().extension();
    if (ext != ".done" && ext != ".json") std::filesystem::remove(entry.path(), ec);
  }
}

}  // namespace cloudforge::pipeline::detail
