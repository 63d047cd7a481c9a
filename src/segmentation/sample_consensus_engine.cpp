#include "segmentation/sample_consensus_engine.hpp"

#include "cloudforge/core/consensus_iterations.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "segmentation/sample_consensus_scoring.hpp"

namespace cloudforge::segmentation::detail {
namespace {

// Hypotheses drawn and scored together: the stopping rule is looked at between batches only, so
// the batch (a constant, never the thread count) fixes which hypotheses are scored.
constexpr std::size_t kBatch = 8;
// LO-RANSAC's non-minimal samples: this many times the minimal sample (Chum et al. use 7 to 14).
constexpr std::size_t kLocalSampleFactor = 7;
constexpr std::size_t kMaxFailures = 1000000;

// `count` distinct indices drawn from `pool` (or from [0, pool_size) when pool is empty).
void draw_distinct(SplitMix& random, std::size_t pool_size, std::span<const std::size_t> pool,
                   std::size_t count, std::vector<std::size_t>& out) {
  out.clear();
  while (out.size() < count) {
    const std::size_t k = random.below(pool_size);
    const std::size_t i = pool.empty() ? k : pool[k];
    if (std::find(out.begin(), out.end(), i) == out.end()) out.push_back(i);
  }
}

struct Candidate {
  Coefficients model{};
  Score score;
  bool found = false;
};

class Search {
 public:
  Search(const SacPoints& points, const ModelSpec& spec, const SacOptions& options,
         const ScoreRule& rule)
      : points_(points), spec_(spec), options_(options), rule_(rule) {}

  Candidate score_one(const Coefficients& model) const {
    const Score s = score_models(spec_, rule_, points_, std::span(&model, 1))[0];
    return {model, s, true};
  }

  // Least squares on the points within factor * threshold, from `start`; nothing if degenerate.
  std::optional<Coefficients> refit_within(const Coefficients& start, double factor) const {
    const auto members = inliers_of(spec_, points_, start, factor * rule_.threshold);
    return fit_least_squares(spec_, points_, members, start);
  }

  // Chum et al.'s local optimisation: an inner RANSAC of non-minimal least-squares samples drawn
  // from the best's inliers, then iterated least squares with a threshold shrinking to t.
  Candidate local_optimise(const Candidate& best, std::uint64_t stream) const {
    const auto inliers = inliers_of(spec_, points_, best.model, rule_.threshold);
    const std::size_t m = sample_size(spec_.type);
    if (inliers.size() <= m) return best;
    SplitMix random(options_.seed ^ (0xA0761D6478BD642Full * (stream + 1)));
    const std::size_t size = std::min(inliers.size() / 2 + 1, kLocalSampleFactor * m);
    std::vector<Coefficients> models;
    std::vector<std::size_t> sample;
    for (std::size_t k = 0; k < options_.lo_iterations; ++k) {
      draw_distinct(random, inliers.size(), inliers, std::max(size, m), sample);
      if (auto fit = fit_least_squares(spec_, points_, sample, best.model)) models.push_back(*fit);
    }
    Candidate out = best;
    if (!models.empty()) {
      const auto scores = score_models(spec_, rule_, points_, models);
      for (std::size_t k = 0; k < models.size(); ++k) {
        if (better(rule_, scores[k], out.score)) out = {models[k], scores[k], true};
      }
    }
    Coefficients model = out.model;
    for (const double factor : {3.0, 7.0 / 3.0, 5.0 / 3.0, 1.0}) {
      const auto fit = refit_within(model, factor);
      if (!fit) break;
      model = *fit;
    }
    const Candidate polished = score_one(model);
    return better(rule_, polished.score, out.score) ? polished : out;
  }

  EngineResult run(const Progress& progress) {
    EngineResult result;
    const std::size_t n = points_.size(), m = sample_size(spec_.type);
    // Degenerate draws allowed before giving up: 100 per hypothesis, at least 1000, at most
    // kMaxFailures (about a second of draws), so a hopeless search always ends.
    const std::size_t max_failures = std::clamp<std::size_t>(
        100 * std::min(options_.max_iterations, kMaxFailures), 1000, kMaxFailures);
    SplitMix random(options_.seed);
    Candidate best;
    std::size_t limit = options_.max_iterations, failures = 0;
    std::vector<Coefficients> batch;
    std::vector<std::size_t> sample;
    while (result.iterations < limit && failures < max_failures) {
      progress.check_cancelled();
      batch.clear();
      const std::size_t want = std::min(kBatch, limit - result.iterations);
      while (batch.size() < want && failures < max_failures) {
        draw_distinct(random, n, {}, m, sample);
        if (auto model = fit_sample(spec_, points_, sample)) {
          batch.push_back(*model);
        } else {
          ++failures;
        }
      }
      if (batch.empty()) break;
      const auto scores = score_models(spec_, rule_, points_, batch);
      bool improved = false;
      for (std::size_t k = 0; k < batch.size(); ++k) {
        if (scores[k].inliers < m) continue;
        if (!best.found || better(rule_, scores[k], best.score)) {
          best = {batch[k], scores[k], true};
          improved = true;
        }
      }
      result.iterations += batch.size();
      if (improved && options_.method == SacMethod::LoRansac) {
        best = local_optimise(best, result.iterations);
      }
      if (best.found) {
        const double ratio = static_cast<double>(best.score.inliers) / static_cast<double>(n);
        limit = std::min(limit,
                         needed_iterations(ratio, m, options_.confidence, options_.max_iterations));
      }
      progress.update(static_cast<double>(result.iterations) / static_cast<double>(limit),
                      "sample consensus");
    }
    if (!best.found) {
      result.note = failures >= max_failures && result.iterations == 0
                        ? "every one of " + std::to_string(failures) +
                              " samples was degenerate or outside the model's constraints"
                        : "no hypothesis of " + std::to_string(result.iterations) + " had " +
                              std::to_string(m) + " inliers";
      return result;
    }
    const double ratio = static_cast<double>(best.score.inliers) / static_cast<double>(n);
    // Uncapped: a search cut short by max_iterations has not met the confidence.
    result.converged =
        needed_iterations(ratio, m, options_.confidence, std::numeric_limits<std::size_t>::max()) <=
        result.iterations;
    result.model = best.model;
    result.inliers = inliers_of(spec_, points_, best.model, rule_.threshold);
    if (options_.refine) {
      // As PCL's optimizeModelCoefficients: one refit on the inliers and a recount, kept unless
      // the fit is degenerate or lost the model (fewer inliers than a sample).
      if (auto fit = fit_least_squares(spec_, points_, result.inliers, best.model)) {
        auto recount = inliers_of(spec_, points_, *fit, rule_.threshold);
        if (recount.size() >= m) {
          result.model = *fit;
          result.inliers = std::move(recount);
        }
      }
    }
    return result;
  }

 private:
  const SacPoints& points_;
  const ModelSpec& spec_;
  const SacOptions& options_;
  ScoreRule rule_;
};

}  // namespace

EngineResult run_sample_consensus(const SacPoints& points, const ModelSpec& spec,
                                  const SacOptions& options, const Progress& progress) {
  ScoreRule rule{.method = options.method, .threshold = options.distance_threshold};
  if (options.method == SacMethod::Mlesac) {
    rule.sigma = options.distance_threshold / 2;
    // Outliers spread uniformly over the points' extent (the bounding-box diagonal).
    Eigen::Vector3d lo = points.point(0), hi = lo;
    for (std::size_t i = 1; i < points.size(); ++i) {
      lo = lo.cwiseMin(points.point(i));
      hi = hi.cwiseMax(points.point(i));
    }
    rule.outlier_density = 1.0 / std::max((hi - lo).norm(), 10 * options.distance_threshold);
  }
  Search search(points, spec, options, rule);
  return search.run(progress);
}

}  // namespace cloudforge::segmentation::detail
