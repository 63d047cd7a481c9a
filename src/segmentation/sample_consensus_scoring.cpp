#include "segmentation/sample_consensus_scoring.hpp"

#include <array>
#include <cmath>

#include "cloudforge/core/parallel.hpp"

namespace cloudforge::segmentation::detail {
namespace {

// Points per block: a block's coordinates (24 KiB) stay in L1 while every model of a batch is
// scored on them, so a batch reads the cloud once rather than once per model.
constexpr std::size_t kBlock = 2048;
// MLESAC's distance histogram: bins over [0, kSpan sigma); farther points are outliers for sure.
constexpr std::size_t kBins = 64;
constexpr double kSpan = 6.0;

struct Partial {
  std::size_t inliers = 0;
  double cost = 0;
};

// Sum of min(d^2, t^2) in 8 fixed lanes (vectorises; NaN counts as t^2).
double truncated_squares(const float* d, std::size_t n, float t2) {
  std::array<float, 8> lane{};
  std::size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    for (std::size_t j = 0; j < 8; ++j) {
      const float s = d[i + j] * d[i + j];
      lane[j] += s < t2 ? s : t2;
    }
  }
  double sum = 0;
  for (; i < n; ++i) {
    const float s = d[i] * d[i];
    sum += s < t2 ? s : t2;
  }
  for (float l : lane) sum += l;
  return sum;
}

std::size_t count_within(const float* d, std::size_t n, float t) {
  std::size_t c = 0;
  for (std::size_t i = 0; i < n; ++i) c += d[i] <= t ? 1 : 0;
  return c;
}

// Negative log-likelihood of the Gaussian + uniform mixture from the histogram, the inlier
// fraction estimated by a few EM steps (Torr and Zisserman 2000).
double mixture_cost(const ScoreRule& rule, const std::uint32_t* hist, std::size_t overflow) {
  const double width = kSpan * rule.sigma / kBins;
  const double norm = 1.0 / (rule.sigma * std::sqrt(2 * M_PI));
  std::array<double, kBins> inlier_density{};
  double total = static_cast<double>(overflow);
  for (std::size_t b = 0; b < kBins; ++b) {
    const double d = (static_cast<double>(b) + 0.5) * width;
    inlier_density[b] = norm * std::exp(-d * d / (2 * rule.sigma * rule.sigma));
    total += hist[b];
  }
  const double out = rule.outlier_density;
  double gamma = 0.5;
  for (int step = 0; step < 5; ++step) {
    double expected = 0;
    for (std::size_t b = 0; b < kBins; ++b) {
      const double in = gamma * inlier_density[b];
      expected += hist[b] * in / (in + (1 - gamma) * out);
    }
    gamma = expected / total;
  }
  double cost = -static_cast<double>(overflow) * std::log((1 - gamma) * out + 1e-300);
  for (std::size_t b = 0; b < kBins; ++b) {
    if (hist[b] == 0) continue;
    cost -= hist[b] * std::log(gamma * inlier_density[b] + (1 - gamma) * out);
  }
  return cost;
}

}  // namespace

bool better(const ScoreRule& rule, const Score& a, const Score& b) {
  if (rule.method == SacMethod::Msac || rule.method == SacMethod::Mlesac) {
    return a.cost < b.cost;
  }
  return a.inliers > b.inliers;
}

std::vector<Score> score_models(const ModelSpec& spec, const ScoreRule& rule,
                                const SacPoints& points, std::span<const Coefficients> models) {
  const std::size_t n = points.size(), h = models.size();
  const std::size_t blocks = (n + kBlock - 1) / kBlock;
  const bool mixture = rule.method == SacMethod::Mlesac;
  std::vector<Partial> partial(blocks * h);
  std::vector<std::uint32_t> hist(mixture ? blocks * h * (kBins + 1) : 0, 0);
  const auto t = static_cast<float>(rule.threshold);
  const float t2 = t * t;
  const auto inv_width = static_cast<float>(kBins / (kSpan * rule.sigma));
  parallel_for(blocks, 1, [&](std::size_t b0, std::size_t b1) {
    std::vector<float> d(kBlock);
    for (std::size_t b = b0; b < b1; ++b) {
      const std::size_t lo = b * kBlock, hi = std::min(n, lo + kBlock), len = hi - lo;
      for (std::size_t m = 0; m < h; ++m) {
        distances(spec, models[m], points, lo, hi, d.data());
        Partial& p = partial[b * h + m];
        p.inliers = count_within(d.data(), len, t);
        if (rule.method == SacMethod::Msac) p.cost = truncated_squares(d.data(), len, t2);
        if (!mixture) continue;
        std::uint32_t* bins = &hist[(b * h + m) * (kBins + 1)];
        for (std::size_t i = 0; i < len; ++i) {
          const float x = d[i] * inv_width;
          ++bins[x < static_cast<float>(kBins) ? static_cast<std::size_t>(x) : kBins];
        }
      }
    }
  });
  std::vector<Score> scores(h);
  std::vector<std::uint32_t> sum(kBins + 1);
  for (std::size_t m = 0; m < h; ++m) {
    std::fill(sum.begin(), sum.end(), 0u);
    for (std::size_t b = 0; b < blocks; ++b) {
      scores[m].inliers += partial[b * h + m].inliers;
      scores[m].cost += partial[b * h + m].cost;
      if (!mixture) continue;
      const std::uint32_t* bins = &hist[(b * h + m) * (kBins + 1)];
      for (std::size_t k = 0; k <= kBins; ++k) sum[k] += bins[k];
    }
    if (mixture) scores[m].cost = mixture_cost(rule, sum.data(), sum[kBins]);
  }
  return scores;
}

std::vector<std::size_t> inliers_of(const ModelSpec& spec, const SacPoints& points,
                                    const Coefficients& model, double threshold) {
  const std::size_t n = points.size();
  const std::size_t blocks = (n + kBlock - 1) / kBlock;
  std::vector<std::vector<std::size_t>> found(blocks);
  const auto t = static_cast<float>(threshold);
  parallel_for(blocks, 1, [&](std::size_t b0, std::size_t b1) {
    std::vector<float> d(kBlock);
    for (std::size_t b = b0; b < b1; ++b) {
      const std::size_t lo = b * kBlock, hi = std::min(n, lo + kBlock);
      distances(spec, model, points, lo, hi, d.data());
      for (std::size_t i = lo; i < hi; ++i) {
        if (d[i - lo] <= t) found[b].push_back(i);
      }
    }
  });
  std::vector<std::size_t> all;
  for (const auto& f : found) all.insert(all.end(), f.begin(), f.end());
  return all;
}

}  // namespace cloudforge::segmentation::detail
