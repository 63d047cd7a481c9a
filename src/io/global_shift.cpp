#include "io/global_shift.hpp"

#include <charconv>
#include <cstdio>
#include <limits>
#include <string_view>

#include "io/text_scan.hpp"

namespace cloudforge::io::detail {

float shifted(double value, double origin) {
  const double local = value - origin;
  constexpr double kMax = std::numeric_limits<float>::max();
  if (local > kMax) return std::numeric_limits<float>::infinity();
  if (local < -kMax) return -std::numeric_limits<float>::infinity();
  return static_cast<float>(local);  // NaN stays NaN
}

void append_coordinate(std::string& out, double origin, float local) {
  if (!std::isfinite(local)) {
    append_number(out, local);
    return;
  }
  char buffer[64];
  const auto shortest =
      std::to_chars(buffer, buffer + sizeof(buffer), local, std::chars_format::fixed);
  int decimals = 0;
  if (shortest.ec == std::errc()) {
    const std::string_view text(buffer, static_cast<std::size_t>(shortest.ptr - buffer));
    const std::size_t dot = text.find('.');
    if (dot != std::string_view::npos) decimals = static_cast<int>(text.size() - dot - 1);
  } else {
    decimals = 9;  // a tiny value whose fixed form does not fit: nanometres are plenty
  }
  decimals = std::min(decimals, 9);
  // Within 1e-9 of exact in double for a whole-metre origin (readers and transforms choose
  // those) and a float local value, so the fixed decimals are those of the local value.
  const double value = origin + static_cast<double>(local);
  const auto fixed =
      std::to_chars(buffer, buffer + sizeof(buffer), value, std::chars_format::fixed, decimals);
  if (fixed.ec != std::errc()) {
    append_number(out, value);  // beyond 1e60 m: shortest form instead
    return;
  }
  out.append(buffer, fixed.ptr);
}

}  // namespace cloudforge::io::detail
