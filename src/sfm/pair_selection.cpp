// Which image pairs to match: all of them for small sets, else each image's nearest images by a
// VLAD global descriptor over a small k-means vocabulary of SIFT descriptors.
#include <algorithm>
#include <cmath>
#include <limits>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/core/split_mix.hpp"
#include "cloudforge/sfm/matching.hpp"

namespace cloudforge {
namespace {

constexpr std::size_t kDim = kSiftDescriptorSize;
constexpr std::size_t kPerImage = 2000;  // strongest descriptors per image in its VLAD vector
constexpr int kIterations = 10;          // Lloyd iterations of the vocabulary's k-means

// Squared distance in a fixed summation order (deterministic on every machine).
float distance2(const float* a, const std::uint8_t* b) {
  float s = 0;
  for (std::size_t k = 0; k < kDim; ++k) {
    const float d = a[k] - static_cast<float>(b[k]);
    s += d * d;
  }
  return s;
}

std::size_t nearest(const std::vector<float>& centres, std::size_t k, const std::uint8_t* d) {
  std::size_t best = 0;
  float best_d = std::numeric_limits<float>::infinity();
  for (std::size_t c = 0; c < k; ++c) {
    const float e = distance2(centres.data() + c * kDim, d);
    if (e < best_d) {
      best_d = e;
      best = c;
    }
  }
  return best;
}

// k-means (k-means++ seeding, then Lloyd) over the sampled descriptors.
std::vector<float> vocabulary(const std::vector<const std::uint8_t*>& sample, std::size_t k,
                              SplitMix64& rng) {
  std::vector<float> centres(k * kDim);
  const auto set_centre = [&](std::size_t c, const std::uint8_t* d) {
    for (std::size_t j = 0; j < kDim; ++j) centres[c * kDim + j] = d[j];
  };
  set_centre(0, sample[rng.below(sample.size())]);
  std::vector<double> d2(sample.size(), std::numeric_limits<double>::infinity());
  for (std::size_t c = 1; c < k; ++c) {
    double total = 0;
    for (std::size_t i = 0; i < sample.size(); ++i) {
      d2[i] = std::min(d2[i],
                       static_cast<double>(distance2(centres.data() + (c - 1) * kDim, sample[i])));
      total += d2[i];
    }
    double pick = total * static_cast<double>(rng.next() >> 11) * 0x1.0p-53;
    std::size_t chosen = sample.size() - 1;
    for (std::size_t i = 0; i < sample.size(); ++i) {
      pick -= d2[i];
      if (pick < 0) {
        chosen = i;
        break;
      }
    }
    set_centre(c, sample[chosen]);
  }
  std::vector<std::size_t> label(sample.size());
  for (int it = 0; it < kIterations; ++it) {
    parallel_for(sample.size(), 256, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) label[i] = nearest(centres, k, sample[i]);
    });
    std::vector<double> sum(k * kDim, 0.0);
    std::vector<std::size_t> count(k, 0);
    for (std::size_t i = 0; i < sample.size(); ++i) {
      ++count[label[i]];
      for (std::size_t j = 0; j < kDim; ++j) sum[label[i] * kDim + j] += sample[i][j];
    }
    for (std::size_t c = 0; c < k; ++c) {
      if (count[c] == 0) continue;  // an empty cluster keeps its centre
      for (std::size_t j = 0; j < kDim; ++j) {
        centres[c * kDim + j] =
            static_cast<float>(sum[c * kDim + j] / static_cast<double>(count[c]));
      }
    }
  }
  return centres;
}

// VLAD: per visual word the sum of residuals, signed square root, per-word and global L2 norm.
std::vector<float> vlad(const SiftFeatures& f, const std::vector<float>& centres, std::size_t k) {
  std::vector<double> v(k * kDim, 0.0);
  const std::size_t n = std::min(f.size(), kPerImage);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* d = f.descriptor(i);
    const std::size_t c = nearest(centres, k, d);
    for (std::size_t j = 0; j < kDim; ++j) v[c * kDim + j] += d[j] - centres[c * kDim + j];
  }
  for (double& x : v) x = x < 0 ? -std::sqrt(-x) : std::sqrt(x);
  for (std::size_t c = 0; c < k; ++c) {
    double s = 0;
    for (std::size_t j = 0; j < kDim; ++j) s += v[c * kDim + j] * v[c * kDim + j];
    if (s > 0) {
      for (std::size_t j = 0; j < kDim; ++j) v[c * kDim + j] /= std::sqrt(s);
    }
  }
  double s = 0;
  for (double x : v) s += x * x;
  std::vector<float> out(v.size());
  for (std::size_t j = 0; j < v.size(); ++j)
    out[j] = s > 0 ? static_cast<float>(v[j] / std::sqrt(s)) : 0.0f;
  return out;
}

}  // namespace

std::vector<ImagePair> select_image_pairs(const std::vector<SiftFeatures>& features,
                                          const PairSelectionOptions& options) {
  if (options.neighbours == 0) throw InvalidArgument("neighbours", "must be at least 1");
  if (options.vocabulary_size < 2 || options.vocabulary_size > 4096) {
    throw InvalidArgument("vocabulary_size", "must be in 2..4096");
  }
  if (options.vocabulary_sample < options.vocabulary_size) {
    throw InvalidArgument("vocabulary_sample", "must be at least vocabulary_size");
  }
  const std::size_t n = features.size();
  for (std::size_t i = 0; i < n; ++i) {
    if (features[i].descriptors.size() != features[i].size() * kDim) {
      throw InvalidArgument(
          "features", "image " + std::to_string(i) + ": descriptors do not match its keypoints");
    }
  }
  if (n <= options.exhaustive_limit || options.neighbours + 1 >= n) return exhaustive_pairs(n);

  // A seeded sample, the same share from each image (its strongest kPerImage).
  SplitMix64 rng(options.seed);
  std::vector<const std::uint8_t*> pool;
  for (const SiftFeatures& f : features) {
    for (std::size_t i = 0; i < std::min(f.size(), kPerImage); ++i) pool.push_back(f.descriptor(i));
  }
  if (pool.size() < options.vocabulary_size) return exhaustive_pairs(n);
  for (std::size_t i = 0; i < std::min(pool.size(), options.vocabulary_sample); ++i) {
    std::swap(pool[i], pool[i + rng.below(pool.size() - i)]);  // partial Fisher-Yates
  }
  pool.resize(std::min(pool.size(), options.vocabulary_sample));
  const std::size_t k = options.vocabulary_size;
  const std::vector<float> centres = vocabulary(pool, k, rng);

  std::vector<std::vector<float>> global(n);
  parallel_for(n, 1, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) global[i] = vlad(features[i], centres, k);
  });
  std::vector<ImagePair> pairs;
  std::vector<std::pair<float, std::uint32_t>> scores(n);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < n; ++j) {
      float s = 0;
      for (std::size_t t = 0; t < global[i].size(); ++t) s += global[i][t] * global[j][t];
      scores[j] = {j == i ? std::numeric_limits<float>::infinity() : -s,
                   static_cast<std::uint32_t>(j)};
    }
    std::partial_sort(scores.begin(),
                      scores.begin() + static_cast<std::ptrdiff_t>(options.neighbours),
                      scores.end());
    for (std::size_t r = 0; r < options.neighbours; ++r) {
      const auto j = scores[r].second;
      const auto a = static_cast<std::uint32_t>(std::min<std::size_t>(i, j));
      const auto b = static_cast<std::uint32_t>(std::max<std::size_t>(i, j));
      if (a != b) pairs.push_back({a, b});
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const ImagePair& p, const ImagePair& q) {
    return p.a != q.a ? p.a < q.a : p.b < q.b;
  });
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  return pairs;
}

}  // namespace cloudforge
