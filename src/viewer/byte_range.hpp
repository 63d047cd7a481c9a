#pragma once
// The one Range header rule every binary response follows (RFC 9110 section 14): a single byte
// range is clamped to the representation and served as 206, one that starts past the end is 416,
// and anything else (no header, another unit, several ranges) gets the whole body with 200.
#include <cstdint>
#include <string>
#include <string_view>

namespace cloudforge::viewer::detail {

struct ByteRangeAnswer {
  enum class Kind { Whole, Part, Unsatisfiable };
  Kind kind = Kind::Whole;
  std::uint64_t offset = 0;  // first byte served (Part)
  std::uint64_t length = 0;  // bytes served (Part: at least 1; Whole: the total)
  std::uint64_t total = 0;   // the representation's size

  int status() const;
  // "bytes 0-9/100" for Part, "bytes */100" for Unsatisfiable, "" for Whole.
  std::string content_range() const;
};

// `header` is the raw Range header value ("" when absent); `total` the body's size in bytes.
// Numbers too large for 64 bits saturate, so they are past the end rather than wrapped.
ByteRangeAnswer answer_range(std::string_view header, std::uint64_t total);

}  // namespace cloudforge::viewer::detail
