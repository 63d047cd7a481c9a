// Pose files as JSON: written one pose per line; read with the line of every entry kept (a
// counting input iterator tells the parser callback where it is), so each error names its line.
#include "cloudforge/io/poses.hpp"

#include <algorithm>
#include <filesystem>
#include <iterator>
#include <map>
#include <string_view>

#include <nlohmann/json.hpp>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/transform.hpp"
#include "io/atomic_file.hpp"
#include "io/mapped_file.hpp"
#include "io/pose_common.hpp"
#include "io/text_scan.hpp"

namespace cloudforge {
namespace {

using io::detail::append_number;
using io::detail::line_at;

constexpr std::string_view kFrame = "scan_to_world";

// Walks the text for nlohmann's parser and leaves in *cursor how far it has read.
struct CountingIterator {
  using iterator_category = std::input_iterator_tag;
  using value_type = char;
  using difference_type = std::ptrdiff_t;
  using pointer = const char*;
  using reference = const char&;
  const char* p = nullptr;
  const char** cursor = nullptr;

  reference operator*() const { return *p; }
  CountingIterator& operator++() {
    *cursor = ++p;
    return *this;
  }
  CountingIterator operator++(int) {
    CountingIterator before = *this;
    ++*this;
    return before;
  }
  bool operator==(const CountingIterator& o) const { return p == o.p; }
};

// Where each pose entry and its keys and matrix numbers were found.
struct EntryLines {
  std::size_t object = 0;
  std::map<std::string, std::size_t> keys;
  std::vector<std::size_t> numbers;
};

struct ParsedFile {
  nlohmann::json root;
  std::size_t poses_line = 0, frame_line = 0;
  std::vector<EntryLines> entries;
};

ParsedFile parse_with_lines(const std::string& path, std::string_view text) {
  ParsedFile out;
  const char* cursor = text.data();
  const CountingIterator first{text.data(), &cursor}, last{text.data() + text.size(), &cursor};
  std::string root_key, entry_key;
  using Event = nlohmann::json::parse_event_t;
  auto track = [&](int depth, Event event, nlohmann::json& parsed) {
    const std::size_t line = line_at(text, static_cast<std::size_t>(cursor - text.data()));
    if (depth == 1 && event == Event::key) {
      root_key = parsed.get<std::string>();
      if (root_key == "poses") out.poses_line = line;
      if (root_key == "frame") out.frame_line = line;
    } else if (root_key == "poses" && depth == 2 &&
               (event == Event::object_start || event == Event::array_start ||
                event == Event::value)) {
      out.entries.push_back({.object = line});  // one per element, whatever its type
    } else if (root_key == "poses" && depth == 3 && event == Event::key && !out.entries.empty()) {
      entry_key = parsed.get<std::string>();
      out.entries.back().keys[entry_key] = line;
    } else if (root_key == "poses" && depth == 4 && entry_key == "matrix" &&
               event == Event::value && !out.entries.empty()) {
      out.entries.back().numbers.push_back(line);
    }
    return true;
  };
  try {
    out.root = nlohmann::json::parse(first, last, track);
  } catch (const nlohmann::json::parse_error& e) {
    // e.byte is 1-based: the line of the last character read, not of a blank before it.
    const std::size_t byte = std::min(e.byte > 0 ? e.byte - 1 : 0, text.size());
    const auto line =
        1 + static_cast<std::size_t>(
                std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(byte), '\n'));
    std::string what = e.what();
    const auto colon = what.find(": ", what.find("column"));
    if (colon != std::string::npos) what = what.substr(colon + 2);
    throw IoError(path, PositionKind::Line, line, "not valid JSON: " + what);
  } catch (const nlohmann::json::exception& e) {  // e.g. a number beyond double's range
    std::string what = e.what();
    const auto bracket = what.find("] ");
    if (bracket != std::string::npos) what = what.substr(bracket + 2);
    throw IoError(path, "not valid JSON: " + what);
  }
  return out;
}

ScanPose read_entry(const std::string& path, const nlohmann::json& entry, const EntryLines& lines,
                    std::size_t index) {
  const std::string which = "pose " + std::to_string(index);
  auto fail = [&](std::size_t line, const std::string& message) {
    throw IoError(path, PositionKind::Line, line, which + ": " + message);
  };
  if (!entry.is_object())
    fail(lines.object, "expected an object {\"scan\": ..., \"matrix\": [16 numbers]}");
  auto key_line = [&](const char* key) {
    const auto it = lines.keys.find(key);
    return it == lines.keys.end() ? lines.object : it->second;
  };
  ScanPose pose;
  if (!entry.contains("scan")) fail(lines.object, "missing key \"scan\" (the scan's name)");
  if (!entry["scan"].is_string()) fail(key_line("scan"), "\"scan\" must be a string");
  pose.scan = entry["scan"].get<std::string>();
  if (!entry.contains("matrix")) {
    fail(lines.object, "missing key \"matrix\" (16 numbers, the row-major 4x4)");
  }
  const nlohmann::json& m = entry["matrix"];
  if (!m.is_array() || m.size() != 16) {
    fail(key_line("matrix"),
         "\"matrix\" must be an array of 16 numbers (the row-major 4x4), has " +
             (m.is_array() ? std::to_string(m.size()) + " values" : m.type_name()));
  }
  Eigen::Matrix4d matrix;
  for (std::size_t k = 0; k < 16; ++k) {
    const std::size_t line = k < lines.numbers.size() ? lines.numbers[k] : key_line("matrix");
    if (!m[k].is_number())
      fail(line,
           "matrix value " + std::to_string(k + 1) + " is " + m[k].dump() + ", expected a number");
    matrix(static_cast<int>(k / 4), static_cast<int>(k % 4)) = m[k].get<double>();
  }
  if (auto why = not_rigid(matrix))
    fail(key_line("matrix"), "the matrix is not a rigid transform: " + *why);
  pose.pose.matrix() = matrix;
  return pose;
}

}  // namespace

void write_pose_json(const std::string& path, std::span<const ScanPose> poses,
                     const PoseWriteOptions& options) {
  io::detail::check_poses(poses, false);
  std::string text = "{\n  \"frame\": \"" + std::string(kFrame) + "\",\n  \"poses\": [";
  for (std::size_t i = 0; i < poses.size(); ++i) {
    text += i == 0 ? "\n    " : ",\n    ";
    text += "{\"scan\": " + nlohmann::json(poses[i].scan).dump() + ", \"matrix\": [";
    for (int k = 0; k < 16; ++k) {
      if (k > 0) text += ", ";
      append_number(text, poses[i].pose.matrix()(k / 4, k % 4));
    }
    text += "]}";
  }
  text += poses.empty() ? "]\n}\n" : "\n  ]\n}\n";
  io::detail::AtomicFile file(path, {.force = options.force});
  file.write(text);
  file.commit();
}

std::vector<ScanPose> read_pose_json(const std::string& path) {
  const io::detail::MappedFile file(path);
  return parse_pose_json(file.bytes(), path);
}

std::vector<ScanPose> parse_pose_json(std::span<const std::byte> bytes, const std::string& path) {
  const std::string_view text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  const ParsedFile parsed = parse_with_lines(path, text);
  const nlohmann::json& root = parsed.root;
  if (!root.is_object())
    throw IoError(path, PositionKind::Line, 1, "expected a JSON object with \"poses\"");
  if (root.contains("frame") && root["frame"] != kFrame) {
    throw IoError(
        path, PositionKind::Line, parsed.frame_line,
        "\"frame\" is " + root["frame"].dump() + ", expected \"" + std::string(kFrame) + "\"");
  }
  if (!root.contains("poses")) {
    throw IoError(path, PositionKind::Line, 1,
                  "missing key \"poses\" (an array of {\"scan\", \"matrix\"})");
  }
  if (!root["poses"].is_array()) {
    throw IoError(path, PositionKind::Line, parsed.poses_line, "\"poses\" must be an array");
  }
  std::vector<ScanPose> out;
  for (std::size_t i = 0; i < root["poses"].size(); ++i) {
    const EntryLines lines =
        i < parsed.entries.size() ? parsed.entries[i] : EntryLines{.object = parsed.poses_line};
    out.push_back(read_entry(path, root["poses"][i], lines, i));
    for (std::size_t k = 0; k < i; ++k) {
      if (out[k].scan == out[i].scan) {
        throw IoError(path, PositionKind::Line, lines.object,
                      "poses[" + std::to_string(i) + "]: scan \"" + out[i].scan +
                          "\" appears twice (also poses[" + std::to_string(k) + "])");
      }
    }
  }
  return out;
}

std::optional<std::vector<Eigen::Isometry3d>> poses_for(std::span<const ScanPose> poses,
                                                        std::span<const std::string> names) {
  std::vector<Eigen::Isometry3d> out;
  for (const std::string& name : names) {
    const auto named = std::find_if(poses.begin(), poses.end(), [&](const ScanPose& p) {
      return !name.empty() && (p.scan == name || std::filesystem::path(p.scan).filename() ==
                                                     std::filesystem::path(name).filename());
    });
    if (named == poses.end()) break;
    out.push_back(named->pose);
  }
  if (out.size() == names.size()) return out;
  if (poses.size() != names.size()) return std::nullopt;
  out.clear();
  for (const ScanPose& p : poses) out.push_back(p.pose);
  return out;
}

std::vector<ScanPose> read_pose_file(const std::string& path) {
  const bool json = path.size() >= 5 && path.compare(path.size() - 5, 5, ".json") == 0;
  return json ? read_pose_json(path) : read_pose_text(path);
}

}  // namespace cloudforge
