#pragma once
// Text <-> binary conversion of one scalar of any ScalarType (internal to io/; shared by the
// ascii PCD, PLY and XYZ codecs).
#include <cstddef>
#include <string>
#include <string_view>

#include "cloudforge/core/scalar_type.hpp"

namespace cloudforge::io::detail {

// Parses `token` as a value of `type` into `out` (scalar_size(type) bytes, native order). Integer
// types reject fractions and out-of-range values; float types accept nan/inf. False on failure.
bool parse_scalar(std::string_view token, ScalarType type, std::byte* out);

// Appends the text of the value at `in` (exact: floats print the shortest round-trip form).
void append_scalar(std::string& out, ScalarType type, const std::byte* in);

// Reverses the byte order of `count` values of `size` bytes each, in place.
void byte_swap(std::byte* data, std::size_t size, std::size_t count);

}  // namespace cloudforge::io::detail
