#include "byte_size.hpp"

#include <cctype>
#include <cmath>
#include <cstdio>

#include "cloudforge/core/error.hpp"

namespace cloudforge::cli {

std::uint64_t parse_byte_size(const std::string& text, const char* flag) {
  std::size_t used = 0;
  double number = 0;
  try {
    number = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  std::string unit;
  for (char c : text.substr(used))
    if (c != ' ') unit += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (unit.size() == 3 && unit[1] == 'i' && unit[2] == 'b') unit.resize(1);
  const std::string units = "bkmgt";
  const std::size_t power = unit.size() == 1 ? units.find(unit[0]) : std::string::npos;
  if (used == 0 || !std::isfinite(number) || number < 0 ||
      (unit.empty() ? number != 0 : power == std::string::npos)) {
    throw InvalidArgument(flag, "expected a size such as 500MiB or 2GiB, got '" + text + "'");
  }
  const double bytes = number * std::pow(1024.0, unit.empty() ? 0 : static_cast<double>(power));
  if (bytes >= 1.8e19) throw InvalidArgument(flag, "'" + text + "' is too large");
  return static_cast<std::uint64_t>(bytes);
}

std::string byte_size_text(std::uint64_t bytes) {
  const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB"};
  double value = static_cast<double>(bytes);
  int u = 0;
  while (value >= 1024 && u < 4) {
    value /= 1024;
    ++u;
  }
  char buf[32];
  std::snprintf(buf, sizeof(buf), u == 0 ? "%.0f %s" : "%.1f %s", value, units[u]);
  return buf;
}

}  // namespace cloudforge::cli
