#pragma once
// Maps a URL path onto a file under a served root without ever leaving it: no `..`, no absolute
// paths, no symlink whose target lies outside the root.
#include <filesystem>
#include <optional>
#include <string_view>

namespace cloudforge::viewer {

// The canonical path of `request` (a decoded URL path such as "/scans/a.pcd", relative to `root`)
// when it exists and lies inside `root` after resolving symlinks; nullopt otherwise (traversal,
// NUL bytes, backslashes, a missing file). Costs one canonicalisation (a stat per component).
std::optional<std::filesystem::path> resolve_under_root(const std::filesystem::path& root,
                                                        std::string_view request);

// Where a file a pipeline names (absolute, or relative to `root`; it need not exist yet) lies,
// when that is inside `root`: no `..` component, no NUL, and the longest existing prefix
// canonicalised (symlinks followed) inside the canonical root, and no dangling link on the way
// (a writer would create the file it names); nullopt otherwise.
std::optional<std::filesystem::path> confine_under_root(const std::filesystem::path& root,
                                                        std::string_view file);

// True when `path` is `root` or inside it, comparing canonical paths component by component.
bool is_inside(const std::filesystem::path& root, const std::filesystem::path& path);

// The Content-Type for a file by its extension ("text/html; charset=utf-8", "image/png", ...;
// "application/octet-stream" for anything unknown).
std::string_view content_type_for(const std::filesystem::path& path);

}  // namespace cloudforge::viewer
