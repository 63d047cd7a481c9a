#pragma once
// PCD header model and parser (internal to io/).
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Geometry>

#include "cloudforge/core/scalar_type.hpp"
#include "cloudforge/io/format.hpp"

namespace cloudforge::io::detail {

struct PcdField {
  std::string name;
  ScalarType type = ScalarType::Float32;
  std::size_t count = 1;
  std::size_t offset = 0;  // byte offset inside one point record (binary / ascii layout)
  std::size_t bytes() const { return scalar_size(type) * count; }
};

struct PcdHeader {
  std::string version;
  std::vector<PcdField> fields;
  std::uint32_t width = 0, height = 1;
  std::size_t points = 0;
  Encoding data = Encoding::Ascii;
  Eigen::Isometry3f viewpoint = Eigen::Isometry3f::Identity();
  std::size_t point_size = 0;   // bytes of one point record
  std::size_t data_offset = 0;  // first byte after the DATA line
  std::size_t data_line = 0;    // line number of the DATA line
  std::size_t fields_line = 0;  // line number of the (last) FIELDS line, for errors about fields
  std::vector<std::string> comments;
};

// Parses the header at the start of `bytes`; throws IoError naming `file` and the line.
PcdHeader parse_pcd_header(std::span<const std::byte> bytes, const std::string& file);

// The header text for `header` (VERSION 0.7), ending with the DATA line and its newline.
std::string format_pcd_header(const PcdHeader& header);

}  // namespace cloudforge::io::detail
