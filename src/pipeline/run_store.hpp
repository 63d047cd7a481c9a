#pragma once
// The run directory: stage outputs saved under content hashes (for --resume and
// --keep-intermediate), writer completion markers and preview files (internal to pipeline/).
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "cloudforge/pipeline/pipeline.hpp"

namespace cloudforge::pipeline::detail {

// 64-bit content hash of a file's bytes (FNV-1a over 8-byte words); throws IoError.
std::uint64_t hash_file(const std::string& path);
// Hash of a stage: its type, parameters, input hashes and, for readers, the file content.
std::uint64_t hash_stage(const StageNode& node, const std::vector<std::uint64_t>& input_hashes);

class RunStore {
 public:
  // Creates workdir/stages and workdir/previews; throws IoError when it cannot.
  explicit RunStore(std::filesystem::path workdir);

  std::optional<Data> load(const StageNode& node, std::size_t index, std::uint64_t hash) const;
  void save(const StageNode& node, std::size_t index, std::uint64_t hash, const Data& data) const;
  bool writer_done(const StageNode& node, std::size_t index, std::uint64_t hash) const;
  void mark_writer_done(const StageNode& node, std::size_t index, std::uint64_t hash) const;
  // Writes a decimated copy of `data` for the viewer; returns its path.
  std::string write_preview(const StageNode& node, std::size_t index, const Data& data,
                            std::size_t max_points) const;
  // A finished stage's report ({"summary", "preview"}), kept beside its output so that a resumed
  // run reports cached stages as fully as fresh ones; nullopt when absent or unreadable.
  void save_report(const StageNode& node, std::size_t index, std::uint64_t hash,
                   const nlohmann::json& report) const;
  std::optional<nlohmann::json> load_report(const StageNode& node, std::size_t index,
                                            std::uint64_t hash) const;
  // Removes saved stage outputs (keeps writer markers, reports and previews).
  void drop_outputs() const;
  const std::filesystem::path& root() const { return root_; }

 private:
  std::filesystem::path output_path(const StageNode& node, std::size_t index, std::uint64_t hash,
                                    const Data* data) const;
  std::filesystem::path root_;
};

}  // namespace cloudforge::pipeline::detail
