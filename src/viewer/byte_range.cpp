// Range header parsing with saturating numbers: nothing a client sends can make an offset or a
// length that reaches past the body.
#include "byte_range.hpp"

#include <algorithm>
#include <cctype>
#include <limits>
#include <optional>

namespace cloudforge::viewer::detail {
namespace {

constexpr std::uint64_t kSaturated = std::numeric_limits<std::uint64_t>::max();

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

// Decimal digits only (no sign, no spaces); saturates at 2^64-1. nullopt when empty or not digits.
std::optional<std::uint64_t> parse_digits(std::string_view s) {
  if (s.empty()) return std::nullopt;
  std::uint64_t value = 0;
  for (const char c : s) {
    if (c < '0' || c > '9') return std::nullopt;
    const auto digit = static_cast<std::uint64_t>(c - '0');
    value = value > (kSaturated - digit) / 10 ? kSaturated : value * 10 + digit;
  }
  return value;
}

bool starts_with_bytes_unit(std::string_view header) {
  constexpr std::string_view kUnit = "bytes=";
  if (header.size() < kUnit.size()) return false;
  for (std::size_t i = 0; i < kUnit.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(header[i])) != kUnit[i]) return false;
  }
  return true;
}

ByteRangeAnswer whole(std::uint64_t total) {
  return {ByteRangeAnswer::Kind::Whole, 0, total, total};
}

}  // namespace

int ByteRangeAnswer::status() const {
  switch (kind) {
    case Kind::Part:
      return 206;
    case Kind::Unsatisfiable:
      return 416;
    case Kind::Whole:
      break;
  }
  return 200;
}

std::string ByteRangeAnswer::content_range() const {
  switch (kind) {
    case Kind::Part:
      return "bytes " + std::to_string(offset) + "-" + std::to_string(offset + length - 1) + "/" +
             std::to_string(total);
    case Kind::Unsatisfiable:
      return "bytes */" + std::to_string(total);
    case Kind::Whole:
      break;
  }
  return "";
}

ByteRangeAnswer answer_range(std::string_view header, std::uint64_t total) {
  header = trim(header);
  // Another unit, or several ranges: a server may ignore Range, so the whole body is sent.
  if (!starts_with_bytes_unit(header)) return whole(total);
  const std::string_view spec = trim(header.substr(6));
  if (spec.find(',') != std::string_view::npos) return whole(total);
  const std::size_t dash = spec.find('-');
  if (dash == std::string_view::npos) return whole(total);
  const std::string_view first_text = trim(spec.substr(0, dash));
  const std::string_view last_text = trim(spec.substr(dash + 1));
  const auto first = parse_digits(first_text);
  const auto last = parse_digits(last_text);
  // Not a range ("bytes=-", "bytes=+1-2", "bytes=1-x"): ignored.
  if ((!first_text.empty() && !first) || (!last_text.empty() && !last) || (!first && !last)) {
    return whole(total);
  }

  const ByteRangeAnswer unsatisfiable{ByteRangeAnswer::Kind::Unsatisfiable, 0, 0, total};
  if (!first) {
    // "-N": the last N bytes.
    if (*last == 0 || total == 0) return unsatisfiable;
    const std::uint64_t length = std::min(*last, total);
    return {ByteRangeAnswer::Kind::Part, total - length, length, total};
  }
  if (last && *last < *first) return whole(total);  // invalid: ignored, as RFC 9110 says
  if (*first >= total) return unsatisfiable;
  const std::uint64_t end = last ? std::min(*last, total - 1) : total - 1;
  return {ByteRangeAnswer::Kind::Part, *first, end - *first + 1, total};
}

}  // namespace cloudforge::viewer::detail
