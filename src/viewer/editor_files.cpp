// Listing, reading and saving the workspace's pipeline files.
#include "editor_files.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <fstream>
#include <sstream>

#include "cloudforge/core/error.hpp"
#include "cloudforge/viewer/path_safety.hpp"

namespace cloudforge::viewer::detail {
namespace {

namespace fs = std::filesystem;

constexpr std::uintmax_t kMaxPipelineBytes = 4 << 20;

bool json_name(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".json";
}

[[noreturn]] void refuse(const std::string& rel, const std::string& why) {
  throw InvalidArgument("path", "'" + rel + "' " + why);
}

// Where `rel` may be written: the canonical file inside `root` (a link's target), or refused.
fs::path save_target(const fs::path& root, const std::string& rel) {
  if (rel.empty()) refuse(rel, "is empty: give a path such as pipelines/mine.json");
  if (rel.find('\0') != std::string::npos || rel.find('\\') != std::string::npos) {
    refuse(rel, "holds a NUL or backslash");
  }
  const fs::path given(rel);
  if (given.is_absolute()) refuse(rel, "is absolute: give a path relative to the workspace");
  for (const fs::path& part : given) {
    if (part == "..") refuse(rel, "climbs out with '..': give a path inside the workspace");
  }
  if (!json_name(given)) refuse(rel, "is not a .json file");
  std::error_code ec;
  const fs::path folder = fs::canonical(root / given.parent_path(), ec);
  if (ec || !fs::is_directory(folder)) refuse(rel, "is in a folder that does not exist");
  if (!is_inside(fs::canonical(root), folder)) refuse(rel, "is in a folder outside the workspace");
  // Run records and the stage cache are the server's: a forged run.json or cache entry would be
  // listed, or trusted by the next run.
  if (is_inside(fs::canonical(root) / ".cloudforge", folder)) {
    refuse(rel, "is in the server's own folder .cloudforge");
  }
  const fs::path file = folder / given.filename();
  if (!fs::exists(fs::symlink_status(file, ec))) return file;
  const fs::path target = fs::canonical(file, ec);
  if (ec || !is_inside(fs::canonical(root), target)) {
    refuse(rel, "is a link out of the workspace");
  }
  if (!fs::is_regular_file(target)) refuse(rel, "is not a regular file");
  if (is_inside(fs::canonical(root) / ".cloudforge", target)) {
    refuse(rel, "is a link into the server's own folder .cloudforge");
  }
  return target;
}

}  // namespace

std::vector<std::string> list_pipelines(const fs::path& root, std::size_t limit) {
  std::vector<std::string> found;
  std::error_code ec;
  const fs::path canonical_root = fs::canonical(root, ec);
  if (ec) return found;
  fs::recursive_directory_iterator it(canonical_root, ec), end;
  for (; !ec && it != end && found.size() < limit; it.increment(ec)) {
    const fs::path name = it->path().filename();
    if (name.string().starts_with(".") || it.depth() > 8) {
      if (it->is_directory(ec)) it.disable_recursion_pending();
      continue;
    }
    if (!json_name(name) || !it->is_regular_file(ec)) continue;
    const std::string rel = fs::relative(it->path(), canonical_root).generic_string();
    if (resolve_under_root(canonical_root, rel)) found.push_back(rel);  // links out are skipped
  }
  std::sort(found.begin(), found.end());
  return found;
}

std::string read_pipeline(const fs::path& root, const std::string& rel) {
  const auto file = resolve_under_root(root, rel);
  if (!file || !fs::is_regular_file(*file) || !json_name(*file)) {
    refuse(rel, "is no .json file under the workspace");
  }
  if (fs::file_size(*file) > kMaxPipelineBytes) refuse(rel, "is larger than 4 MiB");
  std::ifstream in(*file, std::ios::binary);
  if (!in) throw IoError(rel, "cannot be read");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void save_pipeline(const fs::path& root, const std::string& rel, const std::string& text) {
  const fs::path target = save_target(root, rel);
  std::string temp = (target.parent_path() / ("." + target.filename().string() + ".XXXXXX"));
  const int fd = ::mkstemp(temp.data());
  if (fd < 0) throw IoError(rel, "cannot create a temporary file beside it");
  std::size_t written = 0;
  while (written < text.size()) {
    const ssize_t n = ::write(fd, text.data() + written, text.size() - written);
    if (n <= 0) break;
    written += static_cast<std::size_t>(n);
  }
  const bool ok = written == text.size() && ::fsync(fd) == 0 && ::fchmod(fd, 0644) == 0;
  ::close(fd);
  if (!ok || ::rename(temp.c_str(), target.c_str()) != 0) {
    ::unlink(temp.c_str());
    throw IoError(rel, "cannot be written");
  }
}

}  // namespace cloudforge::viewer::detail
