// The octree levels: Morton codes sorted by radix (linear, and the same order whatever the
// thread count), cells grown around the samples axis by axis (three passes of 2 band + 1
// candidates rather than one of (2 band + 1)^3), corners as the sorted union of cell corners.
#include "surface/poisson_octree.hpp"

#include <algorithm>
#include <memory>

#include "cloudforge/core/parallel.hpp"

namespace cloudforge::surface::detail {
namespace {

std::uint64_t mix(std::uint64_t x) {
  x ^= x >> 33;
  x *= 0xFF51AFD7ED558CCDULL;
  x ^= x >> 33;
  return x;
}

// The cells within `band` steps of `cells` along `axis`, inside [0, 2^depth).
std::vector<std::uint64_t> grow_along(const std::vector<std::uint64_t>& cells, int axis, int band,
                                      int depth) {
  const auto n = static_cast<std::int64_t>(1) << depth;
  std::vector<std::uint64_t> out;
  out.reserve(cells.size() * static_cast<std::size_t>(2 * band + 1));
  for (std::uint64_t code : cells) {
    std::array<std::uint32_t, 3> c = morton_decode(code);
    const std::int64_t at = c[axis];
    for (std::int64_t v = std::max<std::int64_t>(0, at - band);
         v <= std::min<std::int64_t>(n - 1, at + band); ++v) {
      c[axis] = static_cast<std::uint32_t>(v);
      out.push_back(morton_encode(c[0], c[1], c[2]));
    }
  }
  sort_unique(out, 3 * depth);
  return out;
}

// The level's cells holding samples (sample cells outside the level are left to coarser ones).
void index_samples(const Samples& samples, int last, Level& level) {
  const int shift = 3 * (last - level.depth);
  for (std::size_t i = 0; i < samples.code.size();) {
    const std::uint64_t c = samples.code[i] >> shift;
    std::size_t end = i + 1;
    while (end < samples.code.size() && samples.code[end] >> shift == c) ++end;
    const std::uint32_t cell = level.cell_index.find(c);
    if (cell != CodeMap::kMissing) {
      level.samples_by_parity[c & 7].push_back(
          static_cast<std::uint32_t>(level.sample_cells.size()));
      level.sample_cells.push_back(cell);
      level.sample_begin.push_back(static_cast<std::uint32_t>(i));
      level.sample_end.push_back(static_cast<std::uint32_t>(end));
    }
    i = end;
  }
}

// The cells of `depth` holding samples whose parent holds at least `min_parent` samples: where
// the samples are too sparse for a depth, it is not refined (its coarser solution stays).
std::vector<std::uint64_t> sample_codes(const Samples& samples, int last, int depth,
                                        double min_parent) {
  const int shift = 3 * (last - depth);
  std::vector<std::uint64_t> codes;
  for (std::size_t i = 0; i < samples.code.size();) {
    const std::uint64_t parent = samples.code[i] >> (shift + 3);
    std::size_t end = i;
    while (end < samples.code.size() && samples.code[end] >> (shift + 3) == parent) ++end;
    if (static_cast<double>(end - i) >= min_parent) {
      for (std::size_t k = i; k < end; ++k) {
        if (codes.empty() || codes.back() != samples.code[k] >> shift) {
          codes.push_back(samples.code[k] >> shift);
        }
      }
    }
    i = end;
  }
  return codes;
}

// Corners as the sorted union of the cells' corners: sorting (code, 8 cell + k) pairs numbers
// every corner and fills cell_corners without a table lookup; a group of 8 is an inner corner.
void add_corners(Level& level) {
  const std::size_t n = level.cells.size();
  std::vector<std::uint64_t> keys(n * 8);
  std::vector<std::uint32_t> slots(n * 8);
  parallel_for(n, 4096, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      const auto c = morton_decode(level.cells[i]);
      for (std::uint32_t k = 0; k < 8; ++k) {
        keys[8 * i + k] = morton_encode(c[0] + (k & 1), c[1] + (k >> 1 & 1), c[2] + (k >> 2));
        slots[8 * i + k] = static_cast<std::uint32_t>(8 * i + k);
      }
    }
  });
  radix_sort(keys, 3 * (level.depth + 1), &slots);
  level.cell_corners.resize(n);
  std::size_t group = 0;
  for (std::size_t i = 0; i < keys.size(); ++i) {
    if (i == 0 || keys[i] != keys[i - 1]) {
      if (i > 0) level.fixed.push_back(!level.full && group < 8);
      level.corners.push_back(keys[i]);
      level.corner_owner.push_back(slots[i]);
      group = 0;
    }
    ++group;
    level.cell_corners[slots[i] / 8][slots[i] % 8] =
        static_cast<std::uint32_t>(level.corners.size() - 1);
  }
  level.fixed.push_back(!level.full && group < 8);
  level.corner_index.build(level.corners);
}

// Keeps the cells whose parent the coarser level keeps, recording it (both lists ascending, and
// a cell's parent code is its code >> 3, so one merge pass).
void keep_children(std::vector<std::uint64_t>& cells, const Level& coarser,
                   std::vector<std::uint32_t>& parent) {
  std::size_t kept = 0, j = 0;
  for (std::uint64_t code : cells) {
    while (j < coarser.cells.size() && coarser.cells[j] < code >> 3) ++j;
    if (j == coarser.cells.size()) break;
    if (coarser.cells[j] != code >> 3) continue;
    cells[kept++] = code;
    parent.push_back(static_cast<std::uint32_t>(j));
  }
  cells.resize(kept);
}

}  // namespace

void radix_sort(std::vector<std::uint64_t>& keys, int bits, std::vector<std::uint32_t>* values) {
  const std::size_t n = keys.size();
  // Uninitialised buffers: the sort writes every element before reading it.
  std::unique_ptr<std::uint64_t[]> kbuf(new std::uint64_t[n]);
  std::unique_ptr<std::uint32_t[]> vbuf(values ? new std::uint32_t[n] : nullptr);
  std::uint64_t* from = keys.data();
  std::uint64_t* to = kbuf.get();
  std::uint32_t* vfrom = values ? values->data() : nullptr;
  std::uint32_t* vto = vbuf.get();
  constexpr int kDigit = 11;  // 2048 buckets: the histogram stays in L1
  constexpr std::uint64_t kMask = (1U << kDigit) - 1;
  std::vector<std::size_t> count(kMask + 2);
  for (int shift = 0; shift < bits; shift += kDigit) {
    std::fill(count.begin(), count.end(), 0);
    for (std::size_t i = 0; i < n; ++i) ++count[((from[i] >> shift) & kMask) + 1];
    if (std::any_of(count.begin() + 1, count.end(), [&](std::size_t c) { return c == n; })) {
      continue;  // every key has the same digit here
    }
    for (std::size_t i = 1; i < count.size(); ++i) count[i] += count[i - 1];
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t at = count[(from[i] >> shift) & kMask]++;
      to[at] = from[i];
      if (vfrom) vto[at] = vfrom[i];
    }
    std::swap(from, to);
    std::swap(vfrom, vto);
  }
  if (from != keys.data()) {
    std::copy(from, from + n, keys.data());
    if (values) std::copy(vfrom, vfrom + n, values->data());
  }
}

void sort_unique(std::vector<std::uint64_t>& keys, int bits) {
  radix_sort(keys, bits);
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
}

void CodeMap::build(const std::vector<std::uint64_t>& codes) {
  std::size_t capacity = 16;
  while (capacity < 2 * codes.size()) capacity *= 2;
  keys_.assign(capacity, ~0ULL);
  values_.assign(capacity, kMissing);
  mask_ = capacity - 1;
  for (std::size_t i = 0; i < codes.size(); ++i) {
    std::uint64_t slot = mix(codes[i]) & mask_;
    while (keys_[slot] != ~0ULL) slot = (slot + 1) & mask_;
    keys_[slot] = codes[i];
    values_[slot] = static_cast<std::uint32_t>(i);
  }
}

std::uint32_t CodeMap::find(std::uint64_t code) const {
  if (keys_.empty()) return kMissing;
  std::uint64_t slot = mix(code) & mask_;
  while (true) {
    const std::uint64_t k = keys_[slot];
    if (k == code) return values_[slot];
    if (k == ~0ULL) return kMissing;
    slot = (slot + 1) & mask_;
  }
}

std::vector<Level> build_levels(const Samples& samples, int first, int last, int band,
                                double min_parent) {
  std::vector<Level> levels;
  for (int d = first; d <= last; ++d) {
    Level level;
    level.depth = d;
    level.full = d == first;
    if (level.full) {
      level.cells.resize(std::size_t{1} << (3 * d));
      for (std::size_t i = 0; i < level.cells.size(); ++i) level.cells[i] = i;
    } else {
      std::vector<std::uint64_t> grown = sample_codes(samples, last, d, min_parent);
      for (int axis = 0; axis < 3; ++axis) grown = grow_along(grown, axis, band, d);
      keep_children(grown, levels.back(), level.parent);
      if (grown.empty()) break;  // too few samples for this depth: the coarser one is the finest
      level.cells = std::move(grown);
    }
    level.cell_index.build(level.cells);
    add_corners(level);
    for (std::size_t i = 0; i < level.cells.size(); ++i) {
      level.by_parity[level.cells[i] & 7].push_back(static_cast<std::uint32_t>(i));
    }
    index_samples(samples, last, level);
    level.sample_of_cell.assign(level.cells.size(), -1);
    for (std::size_t i = 0; i < level.sample_cells.size(); ++i) {
      level.sample_of_cell[level.sample_cells[i]] = static_cast<std::int32_t>(i);
    }
    levels.push_back(std::move(level));
  }
  return levels;
}

}  // namespace cloudforge::surface::detail
