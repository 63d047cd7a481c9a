#include "search/distinct_positions.hpp"

#include <bit>

namespace cloudforge::search::detail {
namespace {

// The bits of a coordinate with -0 folded into +0, so that equal floats hash alike.
std::uint32_t coordinate_bits(float v) {
  return v == 0.0f ? 0u : std::bit_cast<std::uint32_t>(v);
}

std::uint64_t position_hash(const Eigen::Vector3f& p) {
  std::uint64_t h = coordinate_bits(p.x());
  h = h * 0x9E3779B97F4A7C15ull ^ coordinate_bits(p.y());
  h = h * 0x9E3779B97F4A7C15ull ^ coordinate_bits(p.z());
  h *= 0xBF58476D1CE4E5B9ull;
  return h ^ (h >> 31);
}

}  // namespace

DistinctPositions group_positions(std::span<const Eigen::Vector3f> points) {
  DistinctPositions out;
  std::size_t finite = 0;
  for (const auto& p : points) finite += p.allFinite() ? 1 : 0;
  std::size_t slots = 16;
  while (slots < 2 * finite) slots *= 2;
  // Open addressing: a slot holds a position's smallest id + 1 (0: empty) and its number.
  struct Slot {
    std::uint32_t first_plus_one = 0, position = 0;
  };
  std::vector<Slot> table(slots);
  std::vector<std::uint32_t> position_of(points.size(), 0);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3f& p = points[i];
    if (!p.allFinite()) continue;
    std::size_t s = position_hash(p) & (slots - 1);
    while (table[s].first_plus_one != 0 && points[table[s].first_plus_one - 1] != p) {
      s = (s + 1) & (slots - 1);
    }
    if (table[s].first_plus_one == 0) {
      table[s] = {static_cast<std::uint32_t>(i + 1), static_cast<std::uint32_t>(out.first.size())};
      out.first.push_back(static_cast<std::uint32_t>(i));
    }
    position_of[i] = table[s].position;
  }
  if (out.first.size() == finite) {  // no copies: position u is the point first[u]
    out.ids = out.first;
    out.begin.resize(finite + 1);
    for (std::size_t u = 0; u <= finite; ++u) out.begin[u] = static_cast<std::uint32_t>(u);
    return out;
  }
  // Counting sort by position; scanning ids upwards keeps each position's ids ascending.
  out.begin.assign(out.first.size() + 1, 0);
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (points[i].allFinite()) ++out.begin[position_of[i] + 1];
  }
  for (std::size_t u = 0; u < out.first.size(); ++u) out.begin[u + 1] += out.begin[u];
  out.ids.resize(finite);
  std::vector<std::uint32_t> next(out.begin.begin(), out.begin.end() - 1);
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (points[i].allFinite()) out.ids[next[position_of[i]]++] = static_cast<std::uint32_t>(i);
  }
  return out;
}

}  // namespace cloudforge::search::detail
