#include "cloudforge/search/voxel_hash.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <string>

#include "bulk_allocator.hpp"
#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "finite_bounds.hpp"
#include "radix_sort.hpp"

namespace cloudforge {
namespace {

constexpr double kMaxKey = 4611686018427387904.0;  // 2^62: keys and their differences fit int64

void check_voxel_size(float voxel_size) {
  if (!(voxel_size > 0) || !std::isfinite(voxel_size)) {
    throw InvalidArgument(
        "voxel_size", "must be a finite length > 0 (metres), got " + std::to_string(voxel_size));
  }
}

std::int64_t checked_key(double floored) {
  if (!(std::fabs(floored) <= kMaxKey)) {
    throw InvalidArgument("voxel_size",
                          "too small for the cloud's extent: a voxel index passes "
                          "2^62 (or the point is not finite)");
  }
  return static_cast<std::int64_t>(floored);
}

// The voxel rule of a lattice, with its constants precomputed for the per-point loop.
struct KeyRule {
  bool pcl = true;
  float inverse = 0;  // PCL: 1.0f / size, rounded to float as PCL does
  double size = 0;    // exact: the size as a double
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();

  explicit KeyRule(const VoxelLattice& lattice)
      : pcl(!lattice.origin), inverse(1.0f / lattice.voxel_size), size(lattice.voxel_size) {
    if (lattice.origin) origin = lattice.origin->cast<double>();
  }
  // The floored key value on one axis (a double holding an integer, or out of range).
  double value(float p, int axis) const {
    if (pcl) return std::floor(static_cast<double>(p * inverse));
    return std::floor((static_cast<double>(p) - origin[axis]) / size);
  }
  VoxelKey key(const Eigen::Vector3f& p) const {
    return {checked_key(value(p.x(), 0)), checked_key(value(p.y(), 1)),
            checked_key(value(p.z(), 2))};
  }
  // Key of a point known to lie in the checked bounding box: the same floor as value(), by
  // truncation and a correction (std::floor is a libm call on baseline x86-64).
  std::int64_t axis(float p, int a) const {
    if (pcl) return floor_to_int(p * inverse);
    return floor_to_int((static_cast<double>(p) - origin[a]) / size);
  }
  template <typename Real>
  static std::int64_t floor_to_int(Real v) {
    const auto t = static_cast<std::int64_t>(v);
    return t - (static_cast<Real>(t) > v ? 1 : 0);
  }
};

// Mixed-radix packing of a key relative to the bounding keys: x most significant, so packed
// order is lexicographic key order.
struct Packing {
  VoxelKey lo;
  std::uint64_t ny = 1, nz = 1;

  std::uint64_t pack(std::int64_t x, std::int64_t y, std::int64_t z) const {
    return (static_cast<std::uint64_t>(x - lo.x) * ny + static_cast<std::uint64_t>(y - lo.y)) * nz +
           static_cast<std::uint64_t>(z - lo.z);
  }
  // Decoding voxels in ascending order: a step within the same (x, y) column needs no division
  // (instead of two 64-bit divisions per voxel).
  struct Cursor {
    bool valid = false;
    std::uint64_t packed = 0;
    VoxelKey key;
  };
  VoxelKey unpack_next(std::uint64_t packed, Cursor& at) const {
    if (at.valid && packed > at.packed && packed - at.packed < nz) {
      const std::uint64_t z = static_cast<std::uint64_t>(at.key.z - lo.z) + (packed - at.packed);
      if (z < nz) {
        at.key.z = lo.z + static_cast<std::int64_t>(z);
        at.packed = packed;
        return at.key;
      }
    }
    at = {true, packed, unpack(packed)};
    return at.key;
  }
  VoxelKey unpack(std::uint64_t packed) const {
    const std::uint64_t z = packed % nz;
    const std::uint64_t rest = packed / nz;
    return {lo.x + static_cast<std::int64_t>(rest / ny),
            lo.y + static_cast<std::int64_t>(rest % ny), lo.z + static_cast<std::int64_t>(z)};
  }
};

constexpr std::size_t kChunk = std::size_t{1} << 15;  // points per bounds chunk

// Indices are stored in 32 bits (with one value to spare).
void check_point_count(std::size_t n) {
  if (n >= std::numeric_limits<std::uint32_t>::max()) {
    throw InvalidArgument("points", "more than 2^32-2 points (" + std::to_string(n) + ")");
  }
}

// The packing of the keys in the bounding box, and the bits a packed key and an index need.
struct KeyBox {
  Packing packing;
  unsigned key_bits = 0;  // 65 when the box holds more than 2^64 voxels
  unsigned index_bits = 0;
};

KeyBox key_box(const KeyRule& rule, const Eigen::Vector3f& min, const Eigen::Vector3f& max,
               std::size_t n) {
  // Both rules are monotonic in p, so the bounding box's corner keys bound every point's key.
  const VoxelKey lo = rule.key(min), hi = rule.key(max);
  const std::uint64_t nx = static_cast<std::uint64_t>(hi.x - lo.x) + 1;
  KeyBox box{Packing{lo, static_cast<std::uint64_t>(hi.y - lo.y) + 1,
                     static_cast<std::uint64_t>(hi.z - lo.z) + 1}};
  std::uint64_t cells = 0, xy = 0;
  const bool overflow = __builtin_mul_overflow(nx, box.packing.ny, &xy) ||
                        __builtin_mul_overflow(xy, box.packing.nz, &cells);
  box.index_bits = static_cast<unsigned>(std::bit_width(n - 1));
  box.key_bits = overflow ? 65u : static_cast<unsigned>(std::bit_width(cells - 1));
  return box;
}

// The input points with the finite count of each kChunk-point chunk.
struct FiniteChunks {
  std::span<const Eigen::Vector3f> points;
  std::span<const search::detail::FiniteBounds> parts;
  std::size_t count = 0;  // finite points in all
};

// Writes make(i) for every finite point i, compacted in index order (chunk c starts after the
// finite points of the chunks before it), so the sort input needs no second pass.
template <typename Out, typename Make>
void fill_finite(const FiniteChunks& finite, Out& out, Make make) {
  const std::span<const search::detail::FiniteBounds> parts = finite.parts;
  const std::size_t n = finite.points.size();
  std::vector<std::size_t> start(parts.size() + 1, 0);
  for (std::size_t c = 0; c < parts.size(); ++c) start[c + 1] = start[c] + parts[c].count;
  out.resize(finite.count);
  parallel_for(parts.size(), 1, [&, make](std::size_t cb, std::size_t ce) {
    for (std::size_t c = cb; c < ce; ++c) {
      auto* dst = out.data() + start[c];
      const Eigen::Vector3f* src = finite.points.data();
      for (std::size_t i = c * kChunk, e = std::min(n, i + kChunk); i < e; ++i) {
        if (src[i].allFinite()) *dst++ = make(i);
      }
    }
  });
}

// The grid's arrays, filled by build_rows.
struct Rows {
  search::detail::BulkVector<VoxelKey>& keys;
  search::detail::BulkVector<std::uint32_t>& offsets;
  search::detail::BulkVector<std::uint32_t>& order;
};

// Cuts the sorted sequence of m items into voxels in parallel: word(j) identifies the voxel of
// item j, index(j) its point, decode(j, cursor) its key (two passes: count voxel starts per chunk,
// then write, so every chunk knows where its voxels go).
template <typename Word, typename Index, typename Decode>
void build_rows(std::size_t m, Word word, Index index, Decode decode, const Rows& rows) {
  rows.order.resize(m);  // after the sort's scratch is freed: the peak stays at the sort's
  const std::size_t chunk = std::size_t{1} << 16;
  const std::size_t chunks = (m + chunk - 1) / chunk;
  std::vector<std::size_t> first(chunks + 1, 0);
  // Local copies of the accessors and raw pointers: the stores below must not force reloads of
  // captured state through possibly aliasing references.
  parallel_for(chunks, 1, [&, word](std::size_t cb, std::size_t ce) {
    for (std::size_t c = cb; c < ce; ++c) {
      std::size_t starts = 0;
      for (std::size_t j = c * chunk, e = std::min(m, j + chunk); j < e; ++j) {
        starts += (j == 0 || word(j) != word(j - 1)) ? 1 : 0;
      }
      first[c + 1] = starts;
    }
  });
  for (std::size_t c = 0; c < chunks; ++c) first[c + 1] += first[c];
  const std::size_t voxels = first[chunks];
  rows.keys.resize(voxels);
  rows.offsets.resize(voxels + 1);
  rows.offsets[voxels] = static_cast<std::uint32_t>(m);
  std::uint32_t* const order_out = rows.order.data();
  std::uint32_t* const offsets_out = rows.offsets.data();
  VoxelKey* const keys_out = rows.keys.data();
  parallel_for(chunks, 1, [&, word, index, decode](std::size_t cb, std::size_t ce) {
    for (std::size_t c = cb; c < ce; ++c) {
      std::size_t v = first[c];
      Packing::Cursor cursor;
      for (std::size_t j = c * chunk, e = std::min(m, j + chunk); j < e; ++j) {
        order_out[j] = index(j);
        if (j == 0 || word(j) != word(j - 1)) {
          keys_out[v] = decode(j, cursor);
          offsets_out[v] = static_cast<std::uint32_t>(j);
          ++v;
        }
      }
    }
  });
}

// The packed key of a point inside the box. Captures by value: stores into the output must not
// force reloads of the constants.
auto packed_key(const Packing& packing, const KeyRule& rule) {
  return [packing, rule](const Eigen::Vector3f& p) {
    return packing.pack(rule.axis(p.x(), 0), rule.axis(p.y(), 1), rule.axis(p.z(), 2));
  };
}

// One word per point: packed key above, index below; sorting the key bits keeps index order
// (8 bytes per point, the common case).
void sort_into_words(const FiniteChunks& finite, const KeyRule& rule, const KeyBox& box,
                     const Rows& rows) {
  const auto packed_of = packed_key(box.packing, rule);
  const std::span<const Eigen::Vector3f> points = finite.points;
  const unsigned index_bits = box.index_bits;
  search::detail::BulkVector<std::uint64_t> words, scratch;
  fill_finite(finite, words, [packed_of, points, index_bits](std::size_t i) {
    return (packed_of(points[i]) << index_bits) | i;
  });
  search::detail::radix_sort(words, scratch, box.key_bits,
                             [index_bits](std::uint64_t w) { return w >> index_bits; });
  decltype(scratch)().swap(scratch);  // free the sort's second buffer now
  const std::uint64_t index_mask = (std::uint64_t{1} << index_bits) - 1;
  const std::uint64_t* const w = words.data();
  const unsigned ib = index_bits;
  const Packing packing = box.packing;
  build_rows(
      finite.count, [w, ib](std::size_t j) { return w[j] >> ib; },
      [w, index_mask](std::size_t j) { return static_cast<std::uint32_t>(w[j] & index_mask); },
      [w, ib, packing](std::size_t j, Packing::Cursor& at) {
        return packing.unpack_next(w[j] >> ib, at);
      },
      rows);
}

// A 64-bit packed key and a 32-bit index per point, when the two do not share one word.
void sort_packed_items(const FiniteChunks& finite, const KeyRule& rule, const KeyBox& box,
                       const Rows& rows) {
  struct Item {
    std::uint64_t key;
    std::uint32_t index;
  };
  const auto packed_of = packed_key(box.packing, rule);
  const std::span<const Eigen::Vector3f> points = finite.points;
  search::detail::BulkVector<Item> items, scratch;
  fill_finite(finite, items, [packed_of, points](std::size_t i) {
    return Item{packed_of(points[i]), static_cast<std::uint32_t>(i)};
  });
  search::detail::radix_sort(items, scratch, box.key_bits, [](const Item& it) { return it.key; });
  decltype(scratch)().swap(scratch);  // free the sort's second buffer now
  const Item* const it = items.data();
  const Packing packing = box.packing;
  build_rows(
      finite.count, [it](std::size_t j) { return it[j].key; },
      [it](std::size_t j) { return it[j].index; },
      [it, packing](std::size_t j, Packing::Cursor& at) {
        return packing.unpack_next(it[j].key, at);
      },
      rows);
}

// The bounding box holds more than 2^64 voxels: no packing fits, so full keys are sorted (rare;
// single-threaded sort).
void sort_full_keys(const FiniteChunks& finite, const KeyRule& rule, const Rows& rows) {
  struct Item {
    VoxelKey key;
    std::uint32_t index;
  };
  const std::span<const Eigen::Vector3f> points = finite.points;
  search::detail::BulkVector<Item> items;
  fill_finite(finite, items, [&](std::size_t i) {
    const Eigen::Vector3f& p = points[i];
    return Item{{rule.axis(p.x(), 0), rule.axis(p.y(), 1), rule.axis(p.z(), 2)},
                static_cast<std::uint32_t>(i)};
  });
  std::sort(items.begin(), items.end(), [](const Item& a, const Item& b) {
    return a.key != b.key ? a.key < b.key : a.index < b.index;
  });
  const Item* const it = items.data();
  build_rows(
      finite.count, [it](std::size_t j) { return it[j].key; },
      [it](std::size_t j) { return it[j].index; },
      [it](std::size_t j, Packing::Cursor&) { return it[j].key; }, rows);
}

}  // namespace

struct VoxelHashGrid::Storage {
  search::detail::BulkVector<VoxelKey> keys;
  search::detail::BulkVector<std::uint32_t> offsets{0};
  search::detail::BulkVector<std::uint32_t> order;
};

VoxelHashGrid::~VoxelHashGrid() = default;
VoxelHashGrid::VoxelHashGrid(VoxelHashGrid&&) noexcept = default;
VoxelHashGrid& VoxelHashGrid::operator=(VoxelHashGrid&&) noexcept = default;

void VoxelLattice::validate() const {
  check_voxel_size(voxel_size);
  if (origin && !origin->allFinite()) throw InvalidArgument("origin", "must be finite (metres)");
}

VoxelKey voxel_key(const Eigen::Vector3f& point, float voxel_size, const Eigen::Vector3f& origin) {
  check_voxel_size(voxel_size);
  if (!origin.allFinite()) throw InvalidArgument("origin", "must be finite (metres)");
  if (!point.allFinite()) throw InvalidArgument("point", "must be finite");
  return KeyRule(VoxelLattice{voxel_size, origin}).key(point);
}

VoxelKey pcl_voxel_key(const Eigen::Vector3f& point, float voxel_size) {
  check_voxel_size(voxel_size);
  if (!point.allFinite()) throw InvalidArgument("point", "must be finite");
  return KeyRule(VoxelLattice{voxel_size, std::nullopt}).key(point);
}

VoxelKey voxel_key(const Eigen::Vector3f& point, const VoxelLattice& lattice) {
  lattice.validate();
  if (!point.allFinite()) throw InvalidArgument("point", "must be finite");
  return KeyRule(lattice).key(point);
}

VoxelHashGrid::VoxelHashGrid(std::span<const Eigen::Vector3f> points, const VoxelLattice& lattice)
    : points_(points), lattice_(lattice), storage_(std::make_unique<Storage>()) {
  lattice_.validate();
  offsets_ = storage_->offsets;
  check_point_count(points.size());
  // Per-chunk counts let the key pass write the finite points compacted, in parallel.
  std::vector<search::detail::FiniteBounds> parts;
  const search::detail::FiniteBounds bounds =
      search::detail::finite_bounds_by_chunk(points, kChunk, parts);
  if (bounds.count == 0) return;
  min_ = bounds.min;
  max_ = bounds.max;
  const KeyRule rule(lattice_);
  const KeyBox box = key_box(rule, min_, max_, points.size());
  const FiniteChunks finite{points, parts, bounds.count};
  const Rows rows{storage_->keys, storage_->offsets, storage_->order};
  // The narrowest sort that holds the keys: fewer bytes per point is faster and peaks lower.
  if (box.key_bits + box.index_bits <= 64) {
    sort_into_words(finite, rule, box, rows);
  } else if (box.key_bits <= 64) {
    sort_packed_items(finite, rule, box, rows);
  } else {
    sort_full_keys(finite, rule, rows);
  }
  keys_ = storage_->keys;
  offsets_ = storage_->offsets;
  order_ = storage_->order;
}

std::optional<std::size_t> VoxelHashGrid::find(const VoxelKey& key) const {
  const auto it = std::lower_bound(keys_.begin(), keys_.end(), key);
  if (it == keys_.end() || *it != key) return std::nullopt;
  return static_cast<std::size_t>(it - keys_.begin());
}

std::span<const std::uint32_t> VoxelHashGrid::points_in(const VoxelKey& key) const {
  const auto v = find(key);
  if (!v) return {};
  return points_of(*v);
}

void VoxelHashGrid::radius_search(const Eigen::Vector3f& query, float radius,
                                  std::vector<Neighbor>& out) const {
  if (!(radius > 0) || !std::isfinite(radius)) {
    throw InvalidArgument("radius", "must be a finite distance > 0 (metres)");
  }
  out.clear();
  if (keys_.empty() || !query.allFinite()) return;
  // A float box surely containing the query's ball (one ulp outward), clipped to the cloud's box;
  // the key rule is monotonic, so its corner keys bound the keys of every point in the ball.
  constexpr float kInf = std::numeric_limits<float>::infinity();
  Eigen::Vector3f lo, hi;
  for (int a = 0; a < 3; ++a) {
    lo[a] = std::max(std::nextafter(query[a] - radius, -kInf), min_[a]);
    hi[a] = std::min(std::nextafter(query[a] + radius, kInf), max_[a]);
    if (!(lo[a] <= hi[a])) return;
  }
  const KeyRule rule(lattice_);
  const VoxelKey klo{rule.axis(lo.x(), 0), rule.axis(lo.y(), 1), rule.axis(lo.z(), 2)};
  const VoxelKey khi{rule.axis(hi.x(), 0), rule.axis(hi.y(), 1), rule.axis(hi.z(), 2)};
  const float r2 = radius * radius;
  for (std::int64_t x = klo.x; x <= khi.x; ++x) {
    for (std::int64_t y = klo.y; y <= khi.y; ++y) {
      auto it = std::lower_bound(keys_.begin(), keys_.end(), VoxelKey{x, y, klo.z});
      for (; it != keys_.end() && it->x == x && it->y == y && it->z <= khi.z; ++it) {
        for (const std::uint32_t i : points_of(static_cast<std::size_t>(it - keys_.begin()))) {
          const float d = squared_distance(points_[i], query);
          if (d <= r2) out.push_back({i, d});
        }
      }
    }
  }
  std::sort(out.begin(), out.end(), [](const Neighbor& a, const Neighbor& b) {
    return a.squared_distance != b.squared_distance ? a.squared_distance < b.squared_distance
                                                    : a.index < b.index;
  });
}

}  // namespace cloudforge
