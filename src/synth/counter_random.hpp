#pragma once
// Counter-based random numbers for the synthetic data: a value depends on (seed, index) only, so
// results never depend on how a parallel loop was split across threads.
#include <cmath>
#include <cstdint>

namespace cloudforge::synth::detail {

// SplitMix64's finaliser: a bijective mix of 64 bits.
inline std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

// The first 64 random bits of element `index` for `seed`; mix() it again for more.
inline std::uint64_t counter_bits(std::uint64_t seed, std::uint64_t index) {
  return mix(seed * 0x100000001b3ull ^ mix(index));
}

// Uniform in [0, 1) from 53 of the bits.
inline double unit_uniform(std::uint64_t bits) {
  return static_cast<double>(bits >> 11) * 0x1.0p-53;
}

// One N(0, 1) value per (seed, index) (Box-Muller).
inline double gaussian(std::uint64_t seed, std::uint64_t index) {
  const std::uint64_t a = counter_bits(seed, index);
  const std::uint64_t b = mix(a);
  const double u1 = (static_cast<double>(a >> 11) + 1.0) * 0x1.0p-53;
  const double u2 = unit_uniform(b);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

}  // namespace cloudforge::synth::detail
