#pragma once
// Robust kernels for iteratively reweighted least squares (ICP, pose graphs): each turns a
// residual into a weight, so pairs far beyond the kernel's scale count less or not at all.
#include <cmath>
#include <span>

#include "cloudforge/core/named_values.hpp"

namespace cloudforge {

enum class RobustKernel {
  None,          // plain least squares: weight 1
  Huber,         // weight min(1, k/|r|): quadratic near 0, linear beyond k
  Cauchy,        // weight 1 / (1 + (r/k)^2)
  Tukey,         // weight (1 - (r/k)^2)^2 inside k, 0 beyond: a hard cut, the most aggressive
  GemanMcClure,  // weight (k^2 / (k^2 + r^2))^2: redescending, never exactly 0
};
inline constexpr NamedValue<RobustKernel> kRobustKernelNames[] = {
    {RobustKernel::None, "none"},
    {RobustKernel::Huber, "huber"},
    {RobustKernel::Cauchy, "cauchy"},
    {RobustKernel::Tukey, "tukey"},
    {RobustKernel::GemanMcClure, "geman_mcclure"}};

// The IRLS weight of residual `r` under kernel scale `k` (> 0).
inline double robust_weight(RobustKernel kernel, double r, double k) {
  const double u = r / k;
  switch (kernel) {
    case RobustKernel::None:
      return 1;
    case RobustKernel::Huber:
      return std::abs(u) <= 1 ? 1 : 1 / std::abs(u);
    case RobustKernel::Cauchy:
      return 1 / (1 + u * u);
    case RobustKernel::Tukey:
      return std::abs(u) < 1 ? (1 - u * u) * (1 - u * u) : 0;
    case RobustKernel::GemanMcClure:
      return 1 / ((1 + u * u) * (1 + u * u));
  }
  return 1;
}

// The kernel scale that follows the residuals: the kernel's 95%-efficiency tuning constant
// (Huber 1.345, Cauchy 2.385, Tukey 4.685, Geman-McClure 1.0) times a robust estimate of their
// spread (1.4826 * median |r|, the MAD of a zero-mean Gaussian), never below `floor`.
double adaptive_kernel_scale(RobustKernel kernel, std::span<const double> residuals, double floor);

}  // namespace cloudforge
