#pragma once
// OpenCV for the geometric estimators (private to src/sfm): its headers, read as system headers
// (they do not pass our -Wconversion -Werror), and the USAC settings the estimators share.
#pragma GCC system_header
#include <cstddef>
#include <cstdint>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include "cloudforge/core/split_mix.hpp"

namespace cloudforge::sfm_detail {

// Seeded, single-threaded (deterministic) LO-RANSAC with MSAC scoring and inner local
// optimisation; the generator state is drawn from `rng`.
inline cv::UsacParams usac_params(double threshold, double confidence, std::size_t max_iterations,
                                  SplitMix64& rng) {
  cv::UsacParams p;
  p.confidence = confidence;
  p.isParallel = false;
  p.loIterations = 10;
  p.loMethod = cv::LOCAL_OPTIM_INNER_LO;
  p.loSampleSize = 14;
  p.maxIterations = static_cast<int>(max_iterations);
  p.neighborsSearch = cv::NEIGH_GRID;
  p.randomGeneratorState = static_cast<int>(rng.next() & 0x3fffffffu);
  p.sampler = cv::SAMPLING_UNIFORM;
  p.score = cv::SCORE_METHOD_MSAC;
  p.threshold = threshold;
  return p;
}

}  // namespace cloudforge::sfm_detail
