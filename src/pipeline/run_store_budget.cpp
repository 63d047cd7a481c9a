// The run folder's size budget: results of earlier runs go least recently used first; the
// current run's never do.
#include <algorithm>
#include <map>
#include <vector>

#include "pipeline/run_store.hpp"

namespace cloudforge::pipeline::detail {
namespace {

namespace fs = std::filesystem;

struct Result {
  std::vector<fs::path> files;  // output, report, writer marker, preview
  std::uint64_t bytes = 0;
  fs::file_time_type last_used = fs::file_time_type::min();
};

}  // namespace

CacheUse RunStore::keep_within(std::uint64_t budget_bytes,
                               const std::set<std::uint64_t>& in_use) const {
  std::map<std::uint64_t, Result> results;
  const fs::file_time_type now = fs::file_time_type::clock::now();
  std::error_code ec;
  for (const char* sub : {"stages", "previews"}) {
    for (const auto& entry : fs::directory_iterator(root_ / sub, ec)) {
      const auto key = key_of_file(entry.path());
      if (!key || !entry.is_regular_file(ec)) continue;  // temporary files of writes, old names
      Result& r = results[*key];
      // A file's time is when its result was last used: the run that used it touches it.
      if (in_use.count(*key)) fs::last_write_time(entry.path(), now, ec);
      r.files.push_back(entry.path());
      r.bytes += entry.file_size(ec);
      r.last_used = std::max(r.last_used, fs::last_write_time(entry.path(), ec));
    }
  }
  CacheUse use;
  std::vector<std::pair<fs::file_time_type, std::uint64_t>> evictable;
  for (const auto& [key, r] : results) {
    use.bytes += r.bytes;
    if (!in_use.count(key)) evictable.emplace_back(r.last_used, key);
  }
  std::sort(evictable.begin(), evictable.end());
  for (const auto& [time, key] : evictable) {
    if (use.bytes <= budget_bytes) break;
    for (const fs::path& file : results[key].files) fs::remove(file, ec);
    use.bytes -= results[key].bytes;
    ++use.evicted;
  }
  use.results = results.size() - use.evicted;
  return use;
}

}  // namespace cloudforge::pipeline::detail
