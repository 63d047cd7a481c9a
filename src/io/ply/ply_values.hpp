#pragma once
// Value conversions shared by the PLY reader's column decoders, row sources and face reader, and
// the "no property" index (internal to io/).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <type_traits>

namespace cloudforge::io::detail::ply {

constexpr std::size_t kNoProperty = std::numeric_limits<std::size_t>::max();

// Value conversions used by the column decoders.

// Doubles beyond float range become infinities instead of an undefined conversion.
template <typename T>
float to_float(T v) {
  if constexpr (std::is_same_v<T, double>) {
    constexpr double max = std::numeric_limits<float>::max();
    if (v > max) return std::numeric_limits<float>::infinity();
    if (v < -max) return -std::numeric_limits<float>::infinity();
  }
  return static_cast<float>(v);
}

// uchar as stored; other integers scaled from their range; floats scaled from 0..1.
template <typename T>
std::uint8_t to_color8(T v) {
  if constexpr (std::is_same_v<T, std::uint8_t>) {
    return v;
  } else if constexpr (std::is_floating_point_v<T>) {
    if (!(v > T(0))) return 0;  // also NaN
    if (v >= T(1)) return 255;
    return static_cast<std::uint8_t>(static_cast<double>(v) * 255.0 + 0.5);
  } else {
    if (v <= T(0)) return 0;
    constexpr double scale = 255.0 / static_cast<double>(std::numeric_limits<T>::max());
    return static_cast<std::uint8_t>(std::min(255.0, static_cast<double>(v) * scale + 0.5));
  }
}

// Integers as int64 (uint64 beyond its range saturates; it is out of any index range anyway).
template <typename T>
std::int64_t to_int64(T v) {
  if constexpr (std::is_floating_point_v<T>) {
    if (!(std::fabs(v) < 9.0e18)) return std::numeric_limits<std::int64_t>::max();
    return static_cast<std::int64_t>(v);
  } else if constexpr (std::is_same_v<T, std::uint64_t>) {
    constexpr auto max = static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max());
    return static_cast<std::int64_t>(std::min(v, max));
  } else {
    return static_cast<std::int64_t>(v);
  }
}

}  // namespace cloudforge::io::detail::ply
