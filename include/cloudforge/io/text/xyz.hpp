#pragma once
// Plain-text point files (.xyz .xyzn .xyzrgb .txt .csv .pts): one point per line, columns
// separated by spaces, tabs, commas or semicolons.
#include <span>
#include <string>
#include <string_view>

#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/progress.hpp"
#include "cloudforge/io/format.hpp"

namespace cloudforge {

// Columns come from a header line when there is one (a first line of names, optionally after '#'
// or '//': x y z nx ny nz r g b intensity, case-insensitive, with common synonyms such as
// red/green/blue, normal_x); otherwise from the column count: 3 xyz, 4 xyz+intensity, 6 xyz+rgb
// when columns 4-6 of the first line are integers 0..255, else xyz+normals, 7 xyz+rgb+intensity,
// 9 xyz+normals+rgb. Unknown named columns become float extra fields. Blank lines and lines
// starting with '#' or '//' are skipped. Throws IoError with the line number.
// - Header: an unprefixed first line of names must name x, y and z; a '#' or '//' line before the
//   data is the header when it names x, y and z, else a comment. Names may be quoted; a duplicate
//   name is an error; nx ny nz (or r g b) named only in part stay float extra fields.
// - Colours are 0..255 integers (others are an error) unless some colour value in the file has a
//   fraction or exponent: then all are 0..1 floats, clamped and rounded to bytes.
// - .pts files: a first line holding one integer (the point count) is skipped, and 7 columns
//   without a header are x y z intensity r g b.
// - Every data line must hold exactly the column count. Parsed in parallel chunks, joined in file
//   order: the result does not depend on the thread count. Cost: one pass, O(file size).
PointCloud read_xyz(const std::string& path, FileDescription* description = nullptr,
                    const ReadOptions& options = {});
PointCloud parse_xyz(std::span<const std::byte> bytes, std::string_view name,
                     FileDescription* description = nullptr, const ReadOptions& options = {});

// Writes a "# x y z [nx ny nz] [r g b] [intensity] [extra...]" header then one line per point,
// space-separated (comma-separated for .csv, whose header is a plain "x,y,z,..." title row),
// floats in shortest round-trip form, colours as 0..255 integers. Atomic.
// Round trip: points, normals, colours and intensity read back bit for bit. Extra fields do not
// keep their type: each is written in its own type's exact text, a field with count > 1 as
// columns name_0 name_1 ..., and read_xyz makes every one a float32 count-1 field, so float32
// and small integer fields come back with the same values, float64 ones rounded to float32.
struct XyzWriteOptions {
  Progress progress;
  bool force = false;  // replace a read-only target
};
void write_xyz(const std::string& path, const PointCloud& cloud,
               const XyzWriteOptions& options = {});

}  // namespace cloudforge
