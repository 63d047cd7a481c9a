// Wildcard matching of file names (iterative, with one backtrack point: linear in practice and
// never exponential, whatever the pattern).
#include "cloudforge/io/file_pattern.hpp"

#include <algorithm>
#include <filesystem>
#include <system_error>

#include "cloudforge/core/error.hpp"

namespace cloudforge {

namespace fs = std::filesystem;

bool matches_pattern(std::string_view name, std::string_view pattern) {
  std::size_t n = 0, p = 0;
  std::size_t star = std::string_view::npos, resume = 0;
  while (n < name.size()) {
    if (p < pattern.size() && (pattern[p] == '?' || pattern[p] == name[n])) {
      ++n;
      ++p;
    } else if (p < pattern.size() && pattern[p] == '*') {
      star = p++;
      resume = n;
    } else if (star != std::string_view::npos) {
      p = star + 1;  // the last * takes one more character
      n = ++resume;
    } else {
      return false;
    }
  }
  while (p < pattern.size() && pattern[p] == '*') ++p;
  return p == pattern.size();
}

std::vector<std::string> match_files(const std::string& pattern) {
  const fs::path path(pattern);
  const std::string leaf = path.filename().string();
  if (leaf.find_first_of("*?") == std::string::npos) {
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) throw IoError(pattern, "no such file");
    return {pattern};
  }
  const fs::path folder = path.has_parent_path() ? path.parent_path() : fs::path(".");
  std::vector<std::string> names;
  std::error_code ec;
  fs::directory_iterator it(folder, ec);
  if (ec) throw IoError(pattern, "cannot list the folder " + folder.string() + ": " + ec.message());
  for (; it != fs::directory_iterator(); it.increment(ec)) {
    if (ec)
      throw IoError(pattern, "cannot list the folder " + folder.string() + ": " + ec.message());
    const std::string name = it->path().filename().string();
    if (!matches_pattern(name, leaf)) continue;
    // A match that is no file (a folder, a dangling link, a FIFO) is an error, not skipped:
    // skipping one would pair the frames of two patterns wrongly.
    std::error_code type_error;
    if (!fs::is_regular_file(it->path(), type_error)) {
      throw IoError((folder / name).string(),
                    "matches " + pattern +
                        " but is not a regular file (a folder, a dangling "
                        "link or a device): move it away or narrow the pattern");
    }
    names.push_back(name);
  }
  if (names.empty()) throw IoError(pattern, "no file matches");
  std::sort(names.begin(), names.end());
  std::vector<std::string> out;
  for (const std::string& name : names) {
    out.push_back(path.has_parent_path() ? (folder / name).string() : name);
  }
  return out;
}

}  // namespace cloudforge
