#pragma once
// The adaptive octree of poisson_reconstruction: per depth, the kept cells (sorted Morton codes)
// and their corners, which carry the trilinear basis functions. Cells and corners are looked up
// by code in open-addressing tables built once per depth.
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "cloudforge/search/morton.hpp"

namespace cloudforge::surface::detail {

// Cells are keyed by morton_encode (search/morton.hpp): cells of one parent are contiguous and
// code & 7 is the cell's parity class (x & 1, y & 1, z & 1).

// Ascending LSD radix sort of keys below 2^bits; `values` (when not null) are permuted alongside.
void radix_sort(std::vector<std::uint64_t>& keys, int bits,
                std::vector<std::uint32_t>* values = nullptr);
// Sorts and removes duplicates.
void sort_unique(std::vector<std::uint64_t>& keys, int bits);

// Code -> index, open addressing; read-only after build, so lookups may run concurrently.
class CodeMap {
 public:
  static constexpr std::uint32_t kMissing = 0xFFFFFFFFU;
  // Index i for codes[i] (codes distinct).
  void build(const std::vector<std::uint64_t>& codes);
  std::uint32_t find(std::uint64_t code) const;
  std::size_t bytes() const { return keys_.size() * 12; }

 private:
  std::vector<std::uint64_t> keys_;
  std::vector<std::uint32_t> values_;
  std::uint64_t mask_ = 0;
};

// The samples in unit-cube coordinates, sorted by the Morton code of their finest cell.
struct Samples {
  std::vector<Eigen::Vector3f> position;  // in [0, 1)^3
  std::vector<Eigen::Vector3f> normal;    // unit
  std::vector<std::uint64_t> code;        // finest-depth cell, ascending
};

struct Level {
  int depth = 0;
  bool full = false;                                       // every cell of the depth is kept
  std::vector<std::uint64_t> cells;                        // ascending Morton codes
  std::vector<std::array<std::uint32_t, 8>> cell_corners;  // corner c at offset (c&1, c>>1&1, ..)
  std::vector<std::uint64_t> corners;                      // ascending Morton codes
  CodeMap cell_index, corner_index;
  std::vector<std::uint8_t> fixed;          // per corner: 1 = boundary value from the coarser depth
  std::vector<std::uint32_t> corner_owner;  // per corner: 8 cell + k of its first cell
  std::vector<std::uint32_t> parent;        // per cell: index in the coarser level's cells
  std::array<std::vector<std::uint32_t>, 8> by_parity;  // cell indices per parity class
  // Cells holding samples: their index in `cells`, and their samples [begin[i], end[i]).
  std::vector<std::uint32_t> sample_cells;
  std::vector<std::uint32_t> sample_begin, sample_end;
  std::array<std::vector<std::uint32_t>, 8> samples_by_parity;  // indices into sample_cells
  std::vector<std::int32_t> sample_of_cell;  // per cell: index into sample_cells or -1
  std::vector<float> solution;               // per corner: chi
};

// Depths first..last (first complete, the others the sample cells whose parent holds at least
// min_parent samples, grown by `band` cells and kept inside the coarser depth's cells).
std::vector<Level> build_levels(const Samples& samples, int first, int last, int band,
                                double min_parent);

// Weights of the 8 corners of a cell at local position t in [0, 1]^3.
inline std::array<float, 8> trilinear_weights(const Eigen::Vector3f& t) {
  std::array<float, 8> w{};
  for (int c = 0; c < 8; ++c) {
    w[c] = ((c & 1) ? t.x() : 1 - t.x()) * ((c & 2) ? t.y() : 1 - t.y()) *
           ((c & 4) ? t.z() : 1 - t.z());
  }
  return w;
}

}  // namespace cloudforge::surface::detail
