#include "cloudforge/registration/robust_kernel.hpp"

#include <algorithm>
#include <vector>

namespace cloudforge {
namespace {

double tuning_constant(RobustKernel kernel) {
  switch (kernel) {
    case RobustKernel::Huber:
      return 1.345;
    case RobustKernel::Cauchy:
      return 2.385;
    case RobustKernel::Tukey:
      return 4.685;
    case RobustKernel::GemanMcClure:
      return 1.0;
    case RobustKernel::None:
      break;
  }
  return 1.0;
}

}  // namespace

double adaptive_kernel_scale(RobustKernel kernel, std::span<const double> residuals, double floor) {
  if (residuals.empty()) return floor;
  std::vector<double> a(residuals.size());
  std::transform(residuals.begin(), residuals.end(), a.begin(),
                 [](double r) { return std::abs(r); });
  const auto mid = a.begin() + static_cast<std::ptrdiff_t>(a.size() / 2);
  std::nth_element(a.begin(), mid, a.end());
  return std::max(floor, tuning_constant(kernel) * 1.4826 * *mid);
}

}  // namespace cloudforge
