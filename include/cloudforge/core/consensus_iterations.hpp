#pragma once
// The adaptive stopping rule of every RANSAC loop (registration and segmentation share it).
#include <algorithm>
#include <cmath>
#include <cstddef>

namespace cloudforge {

// Draws needed to pick an all-inlier sample of `sample` points with probability `confidence`
// when a fraction `ratio` of the population are inliers (at most `cap`, at least 1).
inline std::size_t needed_iterations(double ratio, std::size_t sample, double confidence,
                                     std::size_t cap) {
  if (!(ratio > 0)) return cap;
  if (ratio >= 1) return 1;
  const double all_inliers = std::pow(ratio, static_cast<double>(sample));
  const double k = std::log1p(-confidence) / std::log1p(-all_inliers);
  if (!std::isfinite(k) || k >= static_cast<double>(cap)) return cap;
  return std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(k)));
}

}  // namespace cloudforge
