#pragma once
// The face fingerprint both sides of bench/compare_organized_mesh.sh print (C++17, header only):
// a sum over faces, so independent of face order, of a hash of the face's pixel indices rotated
// to start at the smallest (which keeps its orientation). Equal sums: the same oriented faces.
#include <algorithm>
#include <cstdint>

inline std::uint64_t face_hash(std::uint32_t a, std::uint32_t b, std::uint32_t c) {
  while (a > b || a > c) {
    const std::uint32_t t = a;
    a = b;
    b = c;
    c = t;
  }
  std::uint64_t h = 1469598103934665603ULL;
  for (std::uint32_t v : {a, b, c}) h = (h ^ v) * 1099511628211ULL;
  return h ^ (h >> 29);
}
