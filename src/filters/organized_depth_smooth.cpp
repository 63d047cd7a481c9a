// Median and bilateral smoothing of an organized cloud's depth.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/filters/organized_depth.hpp"
#include "filters/organized_depth_common.hpp"

namespace cloudforge {
namespace {

void check_window(std::size_t window) {
  if (window == 0 || window % 2 == 0 || window > kMaxDepthWindow) {
    throw InvalidArgument("window", "must be an odd number of pixels in [1, " +
                                        std::to_string(kMaxDepthWindow) + "], got " +
                                        std::to_string(window));
  }
}

// Runs new_depth(row, column, centre depth, buffer) for every valid pixel, row by row in
// parallel, and moves each point along its ray to the depth returned.
template <typename NewDepth>
PointCloud replace_depths(const PointCloud& cloud, NewDepth new_depth) {
  const filters::detail::SensorFrame frame = filters::detail::SensorFrame::of(cloud);
  const std::vector<double> z = filters::detail::pixel_depths(cloud, frame);
  PointCloud out = cloud;
  const std::size_t width = cloud.width;
  parallel_for(cloud.height, 4, [&](std::size_t rb, std::size_t re) {
    std::vector<double> buffer;
    for (std::size_t r = rb; r < re; ++r) {
      for (std::size_t c = 0; c < width; ++c) {
        const std::size_t i = r * width + c;
        if (std::isnan(z[i])) continue;
        const double d = new_depth(z, r, c, buffer);
        if (d != z[i]) out.points[i] = frame.at_depth(cloud.points[i], z[i], d);
      }
    }
  });
  return out;
}

}  // namespace

PointCloud median_filter_depth(const PointCloud& cloud, const MedianDepthOptions& options) {
  filters::detail::require_organized(cloud);
  check_window(options.window);
  if (!(options.max_depth_change >= 0) || !std::isfinite(options.max_depth_change)) {
    throw InvalidArgument("max_depth_change", "must be a finite depth >= 0 metres (0 = no limit)");
  }
  const std::ptrdiff_t half = static_cast<std::ptrdiff_t>(options.window / 2);
  const std::ptrdiff_t width = cloud.width, height = cloud.height;
  const double limit = options.max_depth_change;
  return replace_depths(cloud, [&](const std::vector<double>& z, std::size_t row, std::size_t col,
                                   std::vector<double>& values) {
    const std::ptrdiff_t r = static_cast<std::ptrdiff_t>(row), c = static_cast<std::ptrdiff_t>(col);
    const double centre = z[static_cast<std::size_t>(r * width + c)];
    values.clear();
    for (std::ptrdiff_t y = std::max<std::ptrdiff_t>(0, r - half);
         y <= std::min(height - 1, r + half); ++y) {
      for (std::ptrdiff_t x = std::max<std::ptrdiff_t>(0, c - half);
           x <= std::min(width - 1, c + half); ++x) {
        const double d = z[static_cast<std::size_t>(y * width + x)];
        if (std::isnan(d)) continue;
        if (limit > 0 && std::abs(d - centre) > limit) continue;
        values.push_back(d);
      }
    }
    // values holds the centre at least. Upper middle by nth_element; for an even count the lower
    // middle is the largest value below it.
    const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
    std::nth_element(values.begin(), mid, values.end());
    if (values.size() % 2 == 1) return *mid;
    const double lower = *std::max_element(values.begin(), mid);
    return 0.5 * (lower + *mid);
  });
}

PointCloud bilateral_filter_depth(const PointCloud& cloud, const BilateralDepthOptions& options) {
  filters::detail::require_organized(cloud);
  // The window it implies must fit kMaxDepthWindow (and the cast below must not overflow).
  if (!(options.sigma_spatial > 0) ||
      !(options.sigma_spatial <= static_cast<double>(kMaxDepthWindow / 4))) {
    throw InvalidArgument("sigma_spatial", "must be a number of pixels in (0, " +
                                               std::to_string(kMaxDepthWindow / 4) + "]");
  }
  if (!(options.sigma_depth > 0) || !std::isfinite(options.sigma_depth)) {
    throw InvalidArgument("sigma_depth", "must be a finite depth > 0 metres");
  }
  const std::size_t window =
      options.window != 0 ? options.window
                          : 2 * static_cast<std::size_t>(std::ceil(2 * options.sigma_spatial)) + 1;
  check_window(window);
  const std::ptrdiff_t half = static_cast<std::ptrdiff_t>(window / 2);
  const std::ptrdiff_t width = cloud.width, height = cloud.height;
  // Spatial weights, one per window offset.
  std::vector<double> spatial(window * window);
  for (std::ptrdiff_t dy = -half; dy <= half; ++dy) {
    for (std::ptrdiff_t dx = -half; dx <= half; ++dx) {
      const double d2 = double(dx * dx + dy * dy);
      spatial[static_cast<std::size_t>((dy + half) * std::ptrdiff_t(window) + dx + half)] =
          std::exp(-d2 / (2 * options.sigma_spatial * options.sigma_spatial));
    }
  }
  const double depth_scale = -1.0 / (2 * options.sigma_depth * options.sigma_depth);
  return replace_depths(cloud, [&](const std::vector<double>& z, std::size_t row, std::size_t col,
                                   std::vector<double>&) {
    const std::ptrdiff_t r = static_cast<std::ptrdiff_t>(row), c = static_cast<std::ptrdiff_t>(col);
    const double centre = z[static_cast<std::size_t>(r * width + c)];
    double weights = 0, sum = 0;
    for (std::ptrdiff_t y = std::max<std::ptrdiff_t>(0, r - half);
         y <= std::min(height - 1, r + half); ++y) {
      const double* w_row =
          &spatial[static_cast<std::size_t>((y - r + half) * std::ptrdiff_t(window))];
      for (std::ptrdiff_t x = std::max<std::ptrdiff_t>(0, c - half);
           x <= std::min(width - 1, c + half); ++x) {
        const double d = z[static_cast<std::size_t>(y * width + x)];
        if (std::isnan(d)) continue;
        const double w = w_row[x - c + half] * std::exp((d - centre) * (d - centre) * depth_scale);
        weights += w;
        sum += w * d;
      }
    }
    // The centre's own weight is 1, so weights > 0.
    return sum / weights;
  });
}

}  // namespace cloudforge
