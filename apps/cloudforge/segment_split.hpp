#pragma once
// `cloudforge segment ... --split DIR`: one file per segment of a labelled output.
#include <string>

namespace cloudforge::cli {

// Throws Error unless `dir` is an existing folder (checked before the segmentation runs).
void check_split_folder(const std::string& dir);

// Reads the labelled cloud `output`, and writes each label >= 0 of its segment_id (else
// cluster_id) field to DIR/<output's stem>_<label><output's extension>. Returns the file count.
std::size_t write_segments(const std::string& output, const std::string& dir);

}  // namespace cloudforge::cli
