#pragma once
// PCD (Point Cloud Library) files: reads VERSION .5/.6/0.7 with DATA ascii, binary and
// binary_compressed; writes 0.7.
#include <cstddef>
#include <span>
#include <string>
#include <string_view>

#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/progress.hpp"
#include "cloudforge/io/format.hpp"

namespace cloudforge {

// Field mapping: x y z -> points; normal_x/y/z -> normals; rgb / rgba (packed, F or U typed) ->
// colors, with a non-opaque alpha kept as extra field "alpha" (uint8); intensity -> intensity;
// `_` padding skipped; every other field (COUNT > 1 too) -> extra with its type and count.
// NaN points are kept. Throws IoError with the line (ascii/header) or byte offset (binary).
struct PcdReadOptions {
  Progress progress;
  // False: a valid PCD without x y z (a descriptor file, e.g. only `fpfh`) reads as PCL reads it,
  // its fields kept and its points NaN; true: such a file is an error citing its FIELDS line.
  bool require_xyz = true;
};

PointCloud read_pcd(const std::string& path, FileDescription* description = nullptr,
                    const PcdReadOptions& options = {});
// The same from bytes in memory; `name` is used in error messages.
PointCloud parse_pcd(std::span<const std::byte> bytes, std::string_view name,
                     FileDescription* description = nullptr, const PcdReadOptions& options = {});

struct PcdWriteOptions {
  Encoding encoding = Encoding::Binary;  // Ascii, Binary or Compressed (binary_compressed)
  Progress progress;
  bool force = false;  // replace a read-only target
};

// Writes x y z, normal_x.. , rgb (F4) or rgba (U4, when an "alpha" extra field exists),
// intensity, then extra fields. Atomic: the target is replaced only after a complete write.
void write_pcd(const std::string& path, const PointCloud& cloud,
               const PcdWriteOptions& options = {});

}  // namespace cloudforge
