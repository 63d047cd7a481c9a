#include "segment_split.hpp"

#include <filesystem>

#include "cloudforge/core/error.hpp"

namespace cloudforge::cli {

void check_split_folder(const std::string& dir) {
  std::error_code ec;
  if (std::filesystem::is_directory(dir, ec)) return;
  throw Error("--split " + dir +
              (std::filesystem::exists(dir, ec) ? ": is not a folder"
                                                : ": no such folder (create it first)"));
}

}  // namespace cloudforge::cli
