#include "filters/spatial_order.hpp"

#include <algorithm>
#include <array>
#include <limits>
#include <utility>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"

namespace cloudforge::detail {
namespace {

// Spreads the low 21 bits of x so that two zero bits separate each of them.
std::uint64_t spread_bits(std::uint64_t x) {
  x &= 0x1fffffULL;
  x = (x | (x << 32)) & 0x1f00000000ffffULL;
  x = (x | (x << 16)) & 0x1f0000ff0000ffULL;
  x = (x | (x << 8)) & 0x100f00f00f00f00fULL;
  x = (x | (x << 4)) & 0x10c30c30c30c30c3ULL;
  x = (x | (x << 2)) & 0x1249249249249249ULL;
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

  // Morton codes; non-finite points get the largest code and are dropped after sorting.
  constexpr std::uint64_t kAbsent = std::numeric_limits<std::uint64_t>::max();
  std::vector<std::uint64_t> code(n);
  const Eigen::Vector3d lo = box.lo.cast<double>();
  const double extent = (box.hi - box.lo).cast<double>().maxCoeff();
  const double scale = extent > 0 ? double((1 << 21) - 1) / extent : 0.0;
  parallel_for(n, 1 << 14, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      if (!points[i].allFinite()) {
        code[i] = kAbsent;
        continue;
      }
      std::uint64_t c = 0;
      for (int d = 0; d < 3; ++d) {
        const double q = (double(points[i][d]) - lo[d]) * scale;
        c |= spread_bits(static_cast<std::uint64_t>(std::clamp(q, 0.0, double((1 << 21) - 1))))
             << d;
      }
      code[i] = c;
    }
  });

  // Counting sort on the top bits into buckets, then each bucket sorted on its own in parallel.
  constexpr int kBucketBits = 12;
  constexpr std::size_t kBuckets = std::size_t{1} << kBucketBits;
  const auto bucket_of = [](std::uint64_t c) {
    return c == kAbsent ? kBuckets : static_cast<std::size_t>(c >> (63 - kBucketBits));
  };
  std::vector<std::size_t> start(kBuckets + 2, 0);
  for (std::size_t i = 0; i < n; ++i) ++start[bucket_of(code[i]) + 1];
  for (std::size_t b = 0; b <= kBuckets; ++b) start[b + 1] += start[b];
  const std::size_t finite = start[kBuckets];
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed(finite);
  {
    std::vector<std::size_t> fill(start.begin(), start.end() - 2);
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t b = bucket_of(code[i]);
      if (b < kBuckets) keyed[fill[b]++] = {code[i], static_cast<std::uint32_t>(i)};
    }
  }
  parallel_for(kBuckets, 16, [&](std::size_t bb, std::size_t be) {
    for (std::size_t b = bb; b < be; ++b) {
      std::sort(keyed.begin() + static_cast<std::ptrdiff_t>(start[b]),
                keyed.begin() + static_cast<std::ptrdiff_t>(start[b + 1]));
    }
  });
  std::vector<std::uint32_t> order(finite);
  for (std::size_t j = 0; j < finite; ++j) order[j] = keyed[j].second;
  return order;
}

}  // namespace cloudforge::detail
