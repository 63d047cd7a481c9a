#include "cloudforge/registration/similarity_ransac.hpp"

#include <array>
#include <cmath>
#include <string>

#include "cloudforge/core/error.hpp"
#include "cloudforge/registration/similarity.hpp"
#include "registration/ransac_loop.hpp"

namespace cloudforge {
namespace {

namespace rd = registration::detail;

void check_options(const SimilarityRansacOptions& o) {
  if (!(o.inlier_threshold > 0) || !std::isfinite(o.inlier_threshold)) {
    throw InvalidArgument("inlier_threshold", "must be a finite distance > 0 metres");
  }
  if (o.max_iterations == 0) throw InvalidArgument("max_iterations", "must be > 0");
  if (!(o.confidence > 0 && o.confidence < 1)) {
    throw InvalidArgument("confidence", "must be in (0, 1)");
  }
}

struct Pairs {
  std::vector<Eigen::Vector3f> from, to;
};

// Inliers and their RMS under t, stopping (not found) once `bound` is out of reach.
rd::Hypothesis score(const Pairs& p, const SimilarityTransform& t, double threshold,
                     std::size_t bound) {
  rd::Hypothesis h;
  h.transform = t;
  double sum = 0;
  const double t2 = threshold * threshold;
  for (std::size_t i = 0; i < p.from.size(); ++i) {
    if (h.inliers + (p.from.size() - i) < bound) return h;
    const double d2 = (t.apply(p.from[i].cast<double>()) - p.to[i].cast<double>()).squaredNorm();
    if (!(d2 <= t2)) continue;
    ++h.inliers;
    sum += d2;
  }
  h.rmse = h.inliers == 0 ? 0 : std::sqrt(sum / static_cast<double>(h.inliers));
  h.found = h.inliers >= 3;
  return h;
}

}  // namespace

SimilarityRansacResult estimate_similarity_ransac(std::span<const Eigen::Vector3f> source,
                                                  std::span<const Eigen::Vector3f> target,
                                                  const SimilarityRansacOptions& options) {
  check_options(options);
  if (source.size() != target.size()) {
    throw InvalidArgument("target", "has " + std::to_string(target.size()) + " points for " +
                                        std::to_string(source.size()) + " source points");
  }
  Pairs p;
  std::vector<std::size_t> original;  // index of each finite pair in the input
  for (std::size_t i = 0; i < source.size(); ++i) {
    if (!source[i].allFinite() || !target[i].allFinite()) continue;
    p.from.push_back(source[i]);
    p.to.push_back(target[i]);
    original.push_back(i);
  }
  if (p.from.size() < 3) {
    throw InvalidArgument("source",
                          "needs at least 3 finite pairs, has " + std::to_string(p.from.size()));
  }
  const SimilarityOptions fit{.with_scale = options.with_scale};
  const double threshold = options.inlier_threshold;
  const auto try_one = [&](std::size_t, rd::IterationRandom& random, std::size_t bound) {
    std::array<std::size_t, 3> s{};
    s[0] = random.below(p.from.size());
    do s[1] = random.below(p.from.size());
    while (s[1] == s[0]);
    do s[2] = random.below(p.from.size());
    while (s[2] == s[0] || s[2] == s[1]);
    const std::array<Eigen::Vector3f, 3> a{p.from[s[0]], p.from[s[1]], p.from[s[2]]};
    const std::array<Eigen::Vector3f, 3> b{p.to[s[0]], p.to[s[1]], p.to[s[2]]};
    try {
      return score(p, estimate_similarity(a, b, {}, fit).transform, threshold, bound);
    } catch (const InvalidArgument&) {
      return rd::Hypothesis{};  // collinear sample
    }
  };
  const auto ratio = [&](const rd::Hypothesis& h) {
    return static_cast<double>(h.inliers) / static_cast<double>(p.from.size());
  };
  const rd::LoopResult loop = rd::run_ransac_rounds(options.max_iterations, options.confidence,
                                                    options.seed, 3, try_one, ratio, {});
  SimilarityRansacResult r;
  r.iterations = loop.iterations;
  r.inliers.assign(source.size(), false);
  if (!loop.best.found) return r;
  // Refit on the inliers until the set stops changing (or stops improving).
  rd::Hypothesis best = loop.best;
  for (int round = 0; round < 20; ++round) {
    Pairs in;
    for (std::size_t i = 0; i < p.from.size(); ++i) {
      if ((best.transform.apply(p.from[i].cast<double>()) - p.to[i].cast<double>()).squaredNorm() <=
          threshold * threshold) {
        in.from.push_back(p.from[i]);
        in.to.push_back(p.to[i]);
      }
    }
    rd::Hypothesis refit;
    try {
      refit = score(p, estimate_similarity(in.from, in.to, {}, fit).transform, threshold, 0);
    } catch (const InvalidArgument&) {
      break;
    }
    refit.iteration = best.iteration;
    if (!rd::better(refit, best)) break;
    best = refit;
  }
  r.transform = best.transform;
  r.inlier_count = best.inliers;
  r.rms = best.rmse;
  r.valid = true;
  for (std::size_t i = 0; i < p.from.size(); ++i) {
    r.inliers[original[i]] =
        (best.transform.apply(p.from[i].cast<double>()) - p.to[i].cast<double>()).squaredNorm() <=
        threshold * threshold;
  }
  return r;
}

}  // namespace cloudforge
