#pragma once
// `cloudforge segment ... --split DIR`: the folder the per-segment files go to.
#include <string>

namespace cloudforge::cli {

// Throws Error unless `dir` is an existing folder (checked before the segmentation runs).
void check_split_folder(const std::string& dir);

}  // namespace cloudforge::cli
