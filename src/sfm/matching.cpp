// Brute-force descriptor matching by blocked float GEMM; exhaustive pair lists.
#include "cloudforge/sfm/matching.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Core>

#include "cloudforge/core/error.hpp"

namespace cloudforge {
namespace {

using RowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

void check(const SiftFeatures& f, const char* name) {
  if (f.descriptors.size() != f.keypoints.size() * kSiftDescriptorSize) {
    throw InvalidArgument(name, "has " + std::to_string(f.descriptors.size()) +
                                    " descriptor bytes for " + std::to_string(f.keypoints.size()) +
                                    " keypoints (128 each)");
  }
}

RowMatrix as_float(const SiftFeatures& f) {
  RowMatrix m(static_cast<Eigen::Index>(f.size()), static_cast<Eigen::Index>(kSiftDescriptorSize));
  for (std::size_t i = 0; i < f.descriptors.size(); ++i) m.data()[i] = f.descriptors[i];
  return m;
}

constexpr Eigen::Index kBlock = 1024;  // rows of `a` per GEMM: 1024 x |b| floats (32 MB at 8192)

}  // namespace

std::vector<KeypointMatch> match_descriptors(const SiftFeatures& a, const SiftFeatures& b,
                                             const DescriptorMatchOptions& options) {
  if (!(options.max_ratio > 0 && options.max_ratio <= 1)) {
    throw InvalidArgument("max_ratio", "must be in (0, 1]");
  }
  if (!(options.max_distance > 0) || std::isnan(options.max_distance)) {
    throw InvalidArgument("max_distance", "must be positive");
  }
  check(a, "features a");
  check(b, "features b");
  std::vector<KeypointMatch> matches;
  if (a.size() == 0 || b.size() == 0) return matches;
  // Every product and sum is an integer below 2^24 (128 * 255^2 * 2), so float arithmetic is
  // exact: the distances do not depend on how the GEMM blocks or orders its sums.
  const RowMatrix fa = as_float(a), fb = as_float(b);
  const Eigen::VectorXf na = fa.rowwise().squaredNorm(), nb = fb.rowwise().squaredNorm();
  const Eigen::Index rows = fa.rows(), cols = fb.rows();
  constexpr float kInf = std::numeric_limits<float>::infinity();
  std::vector<float> best(static_cast<std::size_t>(rows), kInf), second(best);
  std::vector<std::int64_t> best_j(static_cast<std::size_t>(rows), -1);
  std::vector<float> col_best(static_cast<std::size_t>(cols), kInf);
  std::vector<std::int64_t> col_best_i(static_cast<std::size_t>(cols), -1);
  RowMatrix dot;
  for (Eigen::Index r0 = 0; r0 < rows; r0 += kBlock) {
    const Eigen::Index n = std::min(kBlock, rows - r0);
    dot.noalias() = fa.middleRows(r0, n) * fb.transpose();
    for (Eigen::Index r = 0; r < n; ++r) {
      const Eigen::Index i = r0 + r;
      float b1 = kInf, b2 = kInf;
      std::int64_t j1 = -1;
      const float* row = dot.data() + r * cols;
      for (Eigen::Index j = 0; j < cols; ++j) {
        const float d = na[i] + nb[j] - 2 * row[j];
        if (d < b1) {
          b2 = b1;
          b1 = d;
          j1 = j;
        } else if (d < b2) {
          b2 = d;
        }
        if (d < col_best[static_cast<std::size_t>(j)]) {  // rows in order: ties keep the lower i
          col_best[static_cast<std::size_t>(j)] = d;
          col_best_i[static_cast<std::size_t>(j)] = i;
        }
      }
      best[static_cast<std::size_t>(i)] = b1;
      second[static_cast<std::size_t>(i)] = b2;
      best_j[static_cast<std::size_t>(i)] = j1;
    }
  }
  const double ratio2 = options.max_ratio * options.max_ratio;
  const double max_d2 = options.max_distance * options.max_distance * 512.0 * 512.0;
  for (Eigen::Index i = 0; i < rows; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const std::int64_t j = best_j[k];
    if (j < 0) continue;
    const double d1 = std::max(0.0f, best[k]), d2 = std::max(0.0f, second[k]);
    if (d1 > max_d2) continue;
    if (std::isfinite(d2) && !(d1 < ratio2 * d2)) continue;  // COLMAP: best >= ratio * second out
    if (options.cross_check && col_best_i[static_cast<std::size_t>(j)] != i) continue;
    matches.push_back({static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j)});
  }
  return matches;
}

std::vector<ImagePair> exhaustive_pairs(std::size_t n) {
  std::vector<ImagePair> pairs;
  if (n > 1) pairs.reserve(n * (n - 1) / 2);
  for (std::size_t a = 0; a < n; ++a) {
    for (std::size_t b = a + 1; b < n; ++b) {
      pairs.push_back({static_cast<std::uint32_t>(a), static_cast<std::uint32_t>(b)});
    }
  }
  return pairs;
}

}  // namespace cloudforge
