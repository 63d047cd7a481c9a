#pragma once
// What the JSON and text pose files share (internal to io/).
#include <cstddef>
#include <span>
#include <string_view>

#include "cloudforge/io/poses.hpp"

namespace cloudforge::io::detail {

// Throws InvalidArgument naming poses[i] for a pose that is not finite and rigid, and, when
// `one_line_names`, for a name that a text header cannot hold (a line break, leading or trailing
// blanks).
void check_poses(std::span<const ScanPose> poses, bool one_line_names);

// The 1-based line of the last non-blank character before `offset` in `text`.
std::size_t line_at(std::string_view text, std::size_t offset);

}  // namespace cloudforge::io::detail
