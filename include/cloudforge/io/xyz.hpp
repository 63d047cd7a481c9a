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
PointCloud read_xyz(const std::string& path, FileDescription* description = nullptr,
                    const Progress& progress = {});
PointCloud parse_xyz(std::span<const std::byte> bytes, std::string_view name,
                     FileDescription* description = nullptr, const Progress& progress = {});

// Writes a "# x y z [nx ny nz] [r g b] [intensity] [extra...]" header then one line per point,
// space-separated (comma-separated for .csv), floats in shortest round-trip form. Atomic.
void write_xyz(const std::string& path, const PointCloud& cloud, const Progress& progress = {});

}  // namespace cloudforge
