#include "search/spatial_order.hpp"

#include <algorithm>
#include <limits>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"

namespace cloudforge::search::detail {
namespace {

// Spreads the low 10 bits of x so that two zero bits separate each of them.
std::uint64_t spread_bits(std::uint64_t x) {
  x &= 0x3ffULL;
  x = (x | (x << 16)) & 0x30000ffULL;
  x = (x | (x << 8)) & 0x300f00fULL;
  x = (x | (x << 4)) & 0x30c30c3ULL;
  x = (x | (x << 2)) & 0x9249249ULL;
  return x;
}

struct Box {
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::infinity());
  Eigen::Vector3f hi = Eigen::Vector3f::Constant(-std::numeric_limits<float>::infinity());
};

}  // namespace

std::vector<std::uint32_t> spatial_order(std::span<const Eigen::Vector3f> points) {
  if (points.size() > std::numeric_limits<std::uint32_t>::max()) {
    throw InvalidArgument("points", "more than 2^32 - 1 points");
  }
  const std::size_t n = points.size();
  const Box box = parallel_reduce(
      n, 1 << 16, Box{},
      [&](std::size_t lo, std::size_t hi) {
        Box b;
        for (std::size_t i = lo; i < hi; ++i) {
          if (!points[i].allFinite()) continue;
          b.lo = b.lo.cwiseMin(points[i]);
          b.hi = b.hi.cwiseMax(points[i]);
        }
        return b;
      },
      [](Box a, const Box& b) {
        a.lo = a.lo.cwiseMin(b.lo);
        a.hi = a.hi.cwiseMax(b.hi);
        return a;
      });

  // Keys (Morton code of a 2^10 grid per axis << 32 | position), finite points only, in
  // position order; a stable radix sort on the code bits then leaves ties in position order.
  constexpr int kBits = 10;
  const Eigen::Vector3d lo = box.lo.cast<double>();
  const double extent = (box.hi - box.lo).cast<double>().maxCoeff();
  const double cells = double((1 << kBits) - 1);
  const double scale = extent > 0 ? cells / extent : 0.0;
  std::vector<std::uint64_t> code(n);
  parallel_for(n, 1 << 14, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      if (!points[i].allFinite()) continue;
      std::uint64_t c = 0;
      for (int d = 0; d < 3; ++d) {
        const double q = std::clamp((double(points[i][d]) - lo[d]) * scale, 0.0, cells);
        c |= spread_bits(static_cast<std::uint64_t>(q)) << d;
      }
      code[i] = (c << 32) | i;
    }
  });
  std::vector<std::uint64_t> keys;
  keys.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (points[i].allFinite()) keys.push_back(code[i]);
  }
  code.clear();
  code.resize(keys.size());
  constexpr int kDigit = 10;
  for (int shift = 32; shift < 32 + 3 * kBits; shift += kDigit) {
    std::vector<std::size_t> start((std::size_t{1} << kDigit) + 1, 0);
    const auto digit = [&](std::uint64_t k) {
      return static_cast<std::size_t>((k >> shift) & ((1u << kDigit) - 1));
    };
    for (std::uint64_t k : keys) ++start[digit(k) + 1];
    for (std::size_t d = 1; d < start.size(); ++d) start[d] += start[d - 1];
    for (std::uint64_t k : keys) code[start[digit(k)]++] = k;
    keys.swap(code);
  }
  std::vector<std::uint32_t> order(keys.size());
  parallel_for(keys.size(), 1 << 14, [&](std::size_t b, std::size_t e) {
    for (std::size_t j = b; j < e; ++j) order[j] = static_cast<std::uint32_t>(keys[j]);
  });
  return order;
}

}  // namespace cloudforge::search::detail
