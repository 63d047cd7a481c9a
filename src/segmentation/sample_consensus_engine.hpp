#pragma once
// Private to segmentation/: the sample consensus search itself (batched draws, parallel scoring,
// adaptive stopping, local optimisation, the final refit) on a prepared point set.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "cloudforge/core/progress.hpp"
#include "cloudforge/segmentation/sample_consensus.hpp"
#include "segmentation/sac_models.hpp"

namespace cloudforge::segmentation::detail {

struct EngineResult {
  std::optional<Coefficients> model;  // nothing when no hypothesis was found
  std::vector<std::size_t> inliers;   // indices into the point set, ascending
  std::size_t iterations = 0;
  bool converged = false;
  std::string note;
};

// options are checked and points hold at least sample_size(spec.type) points.
EngineResult run_sample_consensus(const SacPoints& points, const ModelSpec& spec,
                                  const SacOptions& options, const Progress& progress);

// SplitMix64 (Steele, Lea, Flood 2014): a small generator whose stream is fixed by the standard
// arithmetic, so the draws are the same on every platform and thread count.
class SplitMix {
 public:
  explicit SplitMix(std::uint64_t seed)
      : state_(seed * 0x9E3779B97F4A7C15ull + 0x632BE59BD9B4E019ull) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  // Uniform in [0, n), n > 0 (rejection keeps it unbiased).
  std::size_t below(std::size_t n) {
    const std::uint64_t limit = ~std::uint64_t{0} - (~std::uint64_t{0} % n);
    std::uint64_t x = next();
    while (x >= limit) x = next();
    return static_cast<std::size_t>(x % n);
  }

 private:
  std::uint64_t state_;
};

}  // namespace cloudforge::segmentation::detail
