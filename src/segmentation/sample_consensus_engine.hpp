#pragma once
// Private to segmentation/: the sample consensus search itself (batched draws, parallel scoring,
// adaptive stopping, local optimisation, the final refit) on a prepared point set.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "cloudforge/core/progress.hpp"
#include "cloudforge/core/split_mix.hpp"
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

// The engine's generator: SplitMix64 from a mixed seed (the same draws on every thread count).
class SplitMix : public SplitMix64 {
 public:
  explicit SplitMix(std::uint64_t seed)
      : SplitMix64(seed * 0x9E3779B97F4A7C15ull + 0x632BE59BD9B4E019ull) {}
};

}  // namespace cloudforge::segmentation::detail
