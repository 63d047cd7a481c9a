#pragma once
// The deterministic RANSAC loop shared by the feature RANSAC and the similarity RANSAC: each
// iteration draws from its own generator seeded by (seed, iteration), iterations run in rounds of
// a fixed size, and the best hypothesis is chosen by (more inliers, lower RMSE, lower iteration),
// so the thread count changes only the speed.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "cloudforge/core/consensus_iterations.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/core/progress.hpp"
#include "cloudforge/core/split_mix.hpp"
#include "cloudforge/core/transform.hpp"

namespace cloudforge::registration::detail {

// Iterations per round: the stopping rule and the pruning bound are looked at between rounds
// only (a constant, never the thread count).
inline constexpr std::size_t kRoundSize = 512;

struct Hypothesis {
  SimilarityTransform transform;
  std::size_t inliers = 0;
  double rmse = 0;
  std::size_t iteration = 0;
  bool found = false;
};

// True when a is the better hypothesis: more inliers, then lower RMSE, then the earlier draw.
inline bool better(const Hypothesis& a, const Hypothesis& b) {
  if (a.found != b.found) return a.found;
  if (!a.found) return false;
  if (a.inliers != b.inliers) return a.inliers > b.inliers;
  if (a.rmse != b.rmse) return a.rmse < b.rmse;
  return a.iteration < b.iteration;
}

// SplitMix64 seeded per iteration, so draws never depend on which thread runs them.
class IterationRandom : public SplitMix64 {
 public:
  IterationRandom(std::uint64_t seed, std::uint64_t iteration)
      : SplitMix64(seed * 0x9E3779B97F4A7C15ull ^ (iteration + 1) * 0xD1B54A32D192ED03ull) {
    next();
  }
};

struct LoopResult {
  Hypothesis best;
  std::size_t iterations = 0;
};

// try_one(iteration, random, bound) returns the iteration's hypothesis, or one not found when it
// was rejected or provably has fewer than `bound` inliers (pruning by a hypothesis already seen
// never changes which is best). ratio(best) is the best's inlier fraction of the sampled
// population, for the stopping rule.
template <class Try, class Ratio>
LoopResult run_ransac_rounds(std::size_t max_iterations, double confidence, std::uint64_t seed,
                             std::size_t sample, Try try_one, Ratio ratio,
                             const Progress& progress) {
  LoopResult out;
  std::size_t limit = max_iterations;
  std::atomic<std::size_t> bound{0};
  std::vector<Hypothesis> round(kRoundSize);
  while (out.iterations < limit) {
    progress.check_cancelled();
    const std::size_t first = out.iterations;
    const std::size_t count = std::min(kRoundSize, limit - first);
    parallel_for(count, 8, [&](std::size_t b, std::size_t e) {
      for (std::size_t k = b; k < e; ++k) {
        IterationRandom random(seed, first + k);
        round[k] = try_one(first + k, random, bound.load(std::memory_order_relaxed));
        round[k].iteration = first + k;
        if (!round[k].found) continue;
        std::size_t seen = bound.load(std::memory_order_relaxed);
        while (round[k].inliers > seen &&
               !bound.compare_exchange_weak(seen, round[k].inliers, std::memory_order_relaxed)) {
        }
      }
    });
    for (std::size_t k = 0; k < count; ++k) {
      if (better(round[k], out.best)) out.best = round[k];
    }
    out.iterations = first + count;
    if (out.best.found) {
      limit =
          std::min(limit, needed_iterations(ratio(out.best), sample, confidence, max_iterations));
    }
    progress.update(static_cast<double>(out.iterations) / static_cast<double>(limit), "ransac");
  }
  return out;
}

}  // namespace cloudforge::registration::detail
