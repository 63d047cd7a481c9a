#pragma once
// Morton (Z-order) codes of cells on a grid of up to 2^21 cells per axis: bit 3k of the code is
// bit k of x, 3k + 1 of y, 3k + 2 of z, so sorting by code keeps neighbouring cells close.
#include <array>
#include <cstdint>

namespace cloudforge {

// The low 21 bits of v, bit k moved to bit 3k.
inline std::uint64_t morton_spread(std::uint64_t v) {
  v &= 0x1FFFFFULL;
  v = (v | v << 32) & 0x1F00000000FFFFULL;
  v = (v | v << 16) & 0x1F0000FF0000FFULL;
  v = (v | v << 8) & 0x100F00F00F00F00FULL;
  v = (v | v << 4) & 0x10C30C30C30C30C3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}

// The inverse of morton_spread: bits 0, 3, 6, ... of x packed into the low 21 bits.
inline std::uint32_t morton_compact(std::uint64_t x) {
  x &= 0x1249249249249249ULL;
  x = (x ^ (x >> 2)) & 0x10C30C30C30C30C3ULL;
  x = (x ^ (x >> 4)) & 0x100F00F00F00F00FULL;
  x = (x ^ (x >> 8)) & 0x1F0000FF0000FFULL;
  x = (x ^ (x >> 16)) & 0x1F00000000FFFFULL;
  x = (x ^ (x >> 32)) & 0x1FFFFFULL;
  return static_cast<std::uint32_t>(x);
}

// Coordinates at or above 2^21 lose their high bits.
inline std::uint64_t morton_encode(std::uint64_t x, std::uint64_t y, std::uint64_t z) {
  return morton_spread(x) | morton_spread(y) << 1 | morton_spread(z) << 2;
}

inline std::array<std::uint32_t, 3> morton_decode(std::uint64_t code) {
  return {morton_compact(code), morton_compact(code >> 1), morton_compact(code >> 2)};
}

}  // namespace cloudforge
