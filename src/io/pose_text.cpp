// Pose files as 4x4 text blocks, each optionally after a "scan NAME" header.
#include <array>
#include <set>
#include <string>
#include <vector>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/transform.hpp"
#include "cloudforge/io/poses.hpp"
#include "io/atomic_file.hpp"
#include "io/mapped_file.hpp"
#include "io/pose_common.hpp"
#include "io/text_scan.hpp"

namespace cloudforge {
namespace {

using io::detail::trim;

constexpr std::string_view kHeader = "scan";

bool is_header(std::string_view line) {
  return line.substr(0, kHeader.size()) == kHeader &&
         (line.size() == kHeader.size() || line[kHeader.size()] == ' ' ||
          line[kHeader.size()] == '\t');
}

// The block being read: its header (if any) and the rows so far.
class BlockReader {
 public:
  explicit BlockReader(std::string path) : path_(std::move(path)) {}

  void header(std::string_view line, std::size_t number) {
    if (!rows_.empty() || has_header_) cut_short(number, "a new \"scan\" header");
    const std::string name(trim(line.substr(kHeader.size())));
    if (name.empty()) fail(number, "the \"scan\" header has no name (expected \"scan NAME\")");
    if (!seen_.insert(name).second) fail(number, "scan \"" + name + "\" appears twice");
    name_ = name;
    has_header_ = true;
    header_line_ = number;
  }

  std::set<std::string> seen_;  // header names so far

  void row(std::string_view line, std::size_t number) {
    io::detail::split_tokens(line, tokens_);
    const std::string where = "row " + std::to_string(rows_.size() + 1) + " of " + block_name();
    if (tokens_.size() != 4) {
      fail(number,
           where + ": expected 4 numbers, found " + std::to_string(tokens_.size()) + " values");
    }
    std::array<double, 4> values{};
    for (std::size_t c = 0; c < 4; ++c) {
      if (!io::detail::parse_number(tokens_[c], values[c])) {
        fail(number, where + ": \"" + std::string(tokens_[c]) + "\" is not a number");
      }
    }
    if (rows_.empty()) first_row_line_ = number;
    rows_.push_back(values);
    if (rows_.size() == 4) finish(number);
  }

  // At the end of the file: nothing may be left half read.
  void end(std::size_t last_line) {
    if (!rows_.empty() || has_header_) cut_short(last_line, "the end of the file");
  }

  std::vector<ScanPose> take() { return std::move(poses_); }

 private:
  [[noreturn]] void fail(std::size_t line, const std::string& message) const {
    throw IoError(path_, PositionKind::Line, line, message);
  }

  std::string block_name() const {
    return has_header_ ? "the 4x4 of scan \"" + name_ + "\""
                       : "the 4x4 of pose " + std::to_string(poses_.size());
  }

  [[noreturn]] void cut_short(std::size_t line, const std::string& what) const {
    fail(line,
         block_name() + " has " + std::to_string(rows_.size()) + " rows before " + what +
             " (expected 4 rows of 4 numbers" +
             (has_header_ ? ", from the header on line " + std::to_string(header_line_) : "") +
             ")");
  }

  void finish(std::size_t line) {
    ScanPose pose;
    pose.scan = has_header_ ? name_ : std::string();
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) pose.pose.matrix()(r, c) = rows_[r][c];
    }
    const std::string lines =
        " (lines " + std::to_string(first_row_line_) + "-" + std::to_string(line) + ")";
    if (!pose.pose.matrix().allFinite()) fail(line, block_name() + lines + " is not finite");
    if (auto why = not_rigid(pose.pose.matrix())) {
      fail(line, block_name() + lines + " is not a rigid transform: " + *why);
    }
    poses_.push_back(std::move(pose));
    rows_.clear();
    has_header_ = false;
  }

  std::string path_;
  std::vector<ScanPose> poses_;
  std::vector<std::array<double, 4>> rows_;
  std::vector<std::string_view> tokens_;
  std::string name_;
  bool has_header_ = false;
  std::size_t header_line_ = 0, first_row_line_ = 0;
};

}  // namespace

void write_pose_text(const std::string& path, std::span<const ScanPose> poses,
                     const PoseWriteOptions& options) {
  io::detail::check_poses(poses, true);
  std::string text = "# scan -> world poses: a row-major 4x4 per scan\n";
  for (const ScanPose& p : poses) {
    if (!p.scan.empty()) text += std::string(kHeader) + " " + p.scan + "\n";
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) {
        if (c > 0) text.push_back(' ');
        io::detail::append_number(text, p.pose.matrix()(r, c));
      }
      text.push_back('\n');
    }
  }
  io::detail::AtomicFile file(path, {.force = options.force});
  file.write(text);
  file.commit();
}

std::vector<ScanPose> read_pose_text(const std::string& path) {
  const io::detail::MappedFile file(path);
  return parse_pose_text(file.bytes(), path);
}

std::vector<ScanPose> parse_pose_text(std::span<const std::byte> bytes, const std::string& path) {
  io::detail::LineScanner lines(bytes);
  BlockReader reader(path);
  std::string_view line;
  while (lines.next(line)) {
    const std::string_view t = trim(line);
    if (t.empty() || t.front() == '#') continue;
    if (is_header(t)) {
      reader.header(t, lines.line_number());
    } else {
      reader.row(t, lines.line_number());
    }
  }
  reader.end(lines.line_number());
  return reader.take();
}

}  // namespace cloudforge
