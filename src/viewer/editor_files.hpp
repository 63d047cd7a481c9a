#pragma once
// Pipeline files in the editor's workspace: listed, read and saved atomically, never outside it
// (internal to viewer/).
#include <filesystem>
#include <string>
#include <vector>

namespace cloudforge::viewer::detail {

// Every *.json under `root` as relative paths, sorted; hidden folders (.cloudforge) and links
// out of the root skipped; at most `limit`.
std::vector<std::string> list_pipelines(const std::filesystem::path& root,
                                        std::size_t limit = 2000);
// The text of pipeline `rel` under `root`; throws InvalidArgument (not a .json file inside the
// root) or IoError.
std::string read_pipeline(const std::filesystem::path& root, const std::string& rel);
// Writes `text` to `rel` under `root` through a temporary file renamed into place; throws
// InvalidArgument naming why `rel` is refused (no `..`, absolute path, folder missing or outside
// the root, symlink out, not .json) or IoError when writing fails.
void save_pipeline(const std::filesystem::path& root, const std::string& rel,
                   const std::string& text);

}  // namespace cloudforge::viewer::detail
