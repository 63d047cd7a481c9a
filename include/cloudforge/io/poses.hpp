#pragma once
// Pose files: one rigid scan -> world transform per scan, as JSON or as 4x4 text blocks. Written
// by multiway registration, read by registration.apply and by other tools.
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Geometry>

namespace cloudforge {

struct ScanPose {
  std::string scan;  // the scan's name (usually its file); may be empty in a text file
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // scan coordinates -> world
};

struct PoseWriteOptions {
  bool force = false;  // replace a read-only target (its folder must be writable)
};

// JSON: {"frame": "scan_to_world", "poses": [{"scan": "a.pcd", "matrix": [16 numbers]}, ...]},
// the matrix row-major, numbers in shortest round-trip form. Atomic (never a partial file).
// Throws InvalidArgument naming poses[i] for a non-rigid pose, IoError when it cannot write.
void write_pose_json(const std::string& path, std::span<const ScanPose> poses,
                     const PoseWriteOptions& options = {});

// Reads what write_pose_json writes, bit for bit. "poses" is required, "frame" optional (but
// "scan_to_world" when given), other keys ignored; each pose needs "scan" (a string) and
// "matrix" (16 numbers) whose 4x4 is rigid (core/transform.hpp's not_rigid). Throws IoError
// with the line of the offending entry and what was expected.
std::vector<ScanPose> read_pose_json(const std::string& path);

// Text: "# ..." comment lines and blank lines anywhere; per scan an optional header line
// "scan NAME" then 4 lines of 4 numbers (the row-major 4x4, last row 0 0 0 1), as Open3D and
// many scanners print them. Written with a header per named scan, numbers in shortest round-trip
// form; atomic. A name must fit on one line without leading or trailing blanks
// (InvalidArgument otherwise, as for a non-rigid pose).
void write_pose_text(const std::string& path, std::span<const ScanPose> poses,
                     const PoseWriteOptions& options = {});

// Reads the text form, bit for bit; a block without a header gets an empty name. Throws IoError
// with the line: a row that is not 4 numbers, a block cut short (a header or the end of the file
// before its 4th row), a header without a name, a pose that is not rigid.
std::vector<ScanPose> read_pose_text(const std::string& path);

// read_pose_json for a .json file, read_pose_text for any other.
std::vector<ScanPose> read_pose_file(const std::string& path);

// The pose for each of `names` (scans, frame files): by name when every name is some pose's
// `scan`, or that scan's file name is the name's (paths written elsewhere), else the poses in
// their order; nullopt when neither pairs them (names unmatched and the counts differ). An empty
// name matches nothing. O(names * poses).
std::optional<std::vector<Eigen::Isometry3d>> poses_for(std::span<const ScanPose> poses,
                                                        std::span<const std::string> names);

// The same two readers on bytes in memory; `path` names them in errors (the fuzz targets).
std::vector<ScanPose> parse_pose_json(std::span<const std::byte> bytes, const std::string& path);
std::vector<ScanPose> parse_pose_text(std::span<const std::byte> bytes, const std::string& path);

}  // namespace cloudforge
