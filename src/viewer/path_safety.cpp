// Path checks for everything the server reads from disk.
#include "cloudforge/viewer/path_safety.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <system_error>
#include <utility>

namespace cloudforge::viewer {

namespace fs = std::filesystem;

bool is_inside(const fs::path& root, const fs::path& path) {
  auto r = root.begin(), p = path.begin();
  for (; r != root.end(); ++r, ++p) {
    if (r->empty()) continue;  // a trailing separator on the root
    if (p == path.end() || *r != *p) return false;
  }
  return true;
}

namespace {

// True when a prefix of `path` is a link to nothing: weakly_canonical keeps such a link as a
// plain name, yet a writer follows it and creates the file it names, wherever that is.
bool has_dangling_link(const fs::path& path) {
  fs::path prefix;
  for (const fs::path& part : path) {
    prefix /= part;
    std::error_code ec;
    const fs::file_status link = fs::symlink_status(prefix, ec);
    if (ec || !fs::exists(link)) return false;  // the rest does not exist yet
    if (fs::is_symlink(link) && !fs::exists(fs::status(prefix, ec))) return true;
  }
  return false;
}

}  // namespace

std::optional<fs::path> resolve_under_root(const fs::path& root, std::string_view request) {
  if (request.find('\0') != std::string_view::npos) return std::nullopt;
  if (request.find('\\') != std::string_view::npos) return std::nullopt;  // no Windows tricks
  while (!request.empty() && request.front() == '/') request.remove_prefix(1);
  const fs::path relative{std::string(request)};
  if (relative.is_absolute() || relative.has_root_name()) return std::nullopt;
  // Refuse `..` outright instead of normalising it away: no request needs it.
  for (const fs::path& part : relative) {
    if (part == "..") return std::nullopt;
  }
  std::error_code ec;
  const fs::path canonical_root = fs::canonical(root, ec);
  if (ec) return std::nullopt;
  // canonical() follows every symlink, so a link pointing out of the root is caught here.
  const fs::path target = fs::canonical(canonical_root / relative, ec);
  if (ec || !is_inside(canonical_root, target)) return std::nullopt;
  return target;
}

std::optional<fs::path> confine_under_root(const fs::path& root, std::string_view file) {
  if (file.empty() || file.find('\0') != std::string_view::npos) return std::nullopt;
  const fs::path given{std::string(file)};
  for (const fs::path& part : given) {
    if (part == "..") return std::nullopt;
  }
  std::error_code ec;
  const fs::path canonical_root = fs::canonical(root, ec);
  if (ec) return std::nullopt;
  if (has_dangling_link(given.is_absolute() ? given : canonical_root / given)) return std::nullopt;
  // weakly_canonical resolves the part that exists (every symlink in it) and appends the rest.
  const fs::path target =
      fs::weakly_canonical(given.is_absolute() ? given : canonical_root / given, ec);
  if (ec || !is_inside(canonical_root, target)) return std::nullopt;
  return target;
}

std::string_view content_type_for(const fs::path& path) {
  static constexpr std::array<std::pair<std::string_view, std::string_view>, 12> kTypes{{
      {".html", "text/html; charset=utf-8"},
      {".js", "text/javascript; charset=utf-8"},
      {".mjs", "text/javascript; charset=utf-8"},
      {".css", "text/css; charset=utf-8"},
      {".json", "application/json"},
      {".map", "application/json"},
      {".png", "image/png"},
      {".svg", "image/svg+xml"},
      {".ico", "image/x-icon"},
      {".txt", "text/plain; charset=utf-8"},
      {".jsonl", "application/x-ndjson"},
      {".wasm", "application/wasm"},
  }};
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  for (const auto& [suffix, type] : kTypes) {
    if (ext == suffix) return type;
  }
  return "application/octet-stream";
}

}  // namespace cloudforge::viewer
