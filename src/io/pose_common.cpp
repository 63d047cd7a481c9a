#include "io/pose_common.hpp"

#include <algorithm>
#include <string>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/transform.hpp"

namespace cloudforge::io::detail {
namespace {

bool blank(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n';
}

}  // namespace

void check_poses(std::span<const ScanPose> poses, bool one_line_names) {
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const std::string where = "poses[" + std::to_string(i) + "]";
    if (!poses[i].pose.matrix().allFinite()) throw InvalidArgument(where, "is not finite");
    if (auto why = not_rigid(poses[i].pose.matrix())) {
      throw InvalidArgument(where, "is not rigid: " + *why);
    }
    const std::string& name = poses[i].scan;
    if (one_line_names && (name.find_first_of("\r\n") != std::string::npos ||
                           (!name.empty() && (blank(name.front()) || blank(name.back()))))) {
      throw InvalidArgument(where, "scan name \"" + name +
                                       "\" cannot be a text header (a line break, or blanks at "
                                       "its ends); use the JSON form");
    }
  }
}

std::size_t line_at(std::string_view text, std::size_t offset) {
  offset = std::min(offset, text.size());
  while (offset > 0 && blank(text[offset - 1])) --offset;
  return 1 + static_cast<std::size_t>(std::count(
                 text.begin(), text.begin() + static_cast<std::ptrdiff_t>(offset), '\n'));
}

}  // namespace cloudforge::io::detail
