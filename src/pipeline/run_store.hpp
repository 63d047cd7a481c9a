#pragma once
// The run directory's cache: stage outputs saved under content keys (reused by later runs in the
// same folder), writer markers, previews and the size budget (internal to pipeline/).
#include <cstdint>
#include <filesystem>
#include <optional>
#include <set>
#include <string>

#include "cloudforge/pipeline/pipeline.hpp"

namespace cloudforge::pipeline::detail {

// core/content_hash.hpp's hash_file_content (parallel, mmap): the content part of a key; throws
// IoError.
std::uint64_t hash_file(const std::string& path);
// A stage's key: the tool's id, its type, parameters, its inputs' keys and, for readers, the
// content of the file read.
std::uint64_t hash_stage(const StageNode& node, const std::vector<std::uint64_t>& input_hashes,
                         const std::string& tool_id);

// What the budget left in the run folder.
struct CacheUse {
  std::uint64_t bytes = 0;  // kept, previews included
  std::size_t results = 0;  // kept stage results
  std::size_t evicted = 0;  // results removed by this call
};

// `path` (a file of the run folder) with whatever was there removed, a link included, so that
// writing it never writes through a link planted in the folder.
std::string own_file(const std::filesystem::path& path);

class RunStore {
 public:
  // Creates workdir/stages and workdir/previews; throws IoError when it cannot.
  explicit RunStore(std::filesystem::path workdir);

  std::optional<Data> load(const StageNode& node, std::uint64_t hash) const;
  void save(std::uint64_t hash, const Data& data) const;
  // True when the writer made this exact output and its file is still what it wrote.
  bool writer_done(const StageNode& node, std::uint64_t hash) const;
  void mark_writer_done(const StageNode& node, std::uint64_t hash) const;
  // Writes a decimated copy of `data` for the viewer; returns its path.
  std::string write_preview(const StageNode& node, std::uint64_t hash, const Data& data,
                            std::size_t max_points) const;
  // A finished stage's report ({"summary", "preview"}), kept beside its output so that a cached
  // stage is reported as fully as a fresh one; nullopt when absent or unreadable.
  void save_report(std::uint64_t hash, const nlohmann::json& report) const;
  std::optional<nlohmann::json> load_report(std::uint64_t hash) const;
  // Marks the results of `in_use` as just used, then removes the least recently used others
  // until the folder's results fit in `budget_bytes` (run_store_budget.cpp).
  CacheUse keep_within(std::uint64_t budget_bytes, const std::set<std::uint64_t>& in_use) const;
  const std::filesystem::path& root() const { return root_; }

 private:
  std::filesystem::path output_path(const StageNode& node, std::uint64_t hash,
                                    const Data* data) const;
  std::filesystem::path root_;
};

// The key a run-folder file belongs to ("HASH.pcd", "TAG.HASH.ply"), nullopt for other files.
std::optional<std::uint64_t> key_of_file(const std::filesystem::path& file);
// The 16 hex digits of a key.
std::string key_text(std::uint64_t key);

}  // namespace cloudforge::pipeline::detail
