#pragma once
// Per-point descriptor histograms, the result type of every histogram feature (FPFH, PFH).
#include <cstddef>
#include <span>
#include <vector>

namespace cloudforge {

struct FeatureHistograms {
  std::size_t bins = 0;       // values per point
  std::vector<float> values;  // point-major: point i's histogram is values[i * bins .. + bins)
  std::size_t invalid = 0;    // points whose histogram is NaN (no finite position or normal)

  std::span<const float> of(std::size_t i) const { return {values.data() + i * bins, bins}; }
};

}  // namespace cloudforge
