// Filling a chart's atlas rectangle from its view: masked bilinear samples, gutter dilation.
#include <cmath>

#include "rgbd/texture_atlas_detail.hpp"
#include "rgbd/texture_views.hpp"

namespace cloudforge::rgbd::detail {

// A chart's texels (row-major, width x height): texel (x, y) is image position origin + (x, y) /
// scale, sampled bilinearly from the pixels whose visible face belongs to the chart (no occluder
// or neighbouring surface bleeds in); texels with none such take the mean of filled 4-neighbours,
// `passes` times (the gutter's dilation), and any left the plain bilinear sample.
std::vector<Eigen::Vector3f> fill_chart(const ChartSource& source, const Eigen::Vector2d& origin,
                                        double scale, std::uint32_t width, std::uint32_t height,
                                        std::uint32_t passes) {
  const Image& image = source.image;
  std::vector<Eigen::Vector3f> texels(static_cast<std::size_t>(width) * height,
                                      Eigen::Vector3f::Zero());
  std::vector<std::uint8_t> filled(texels.size(), 0);
  auto own = [&](std::int64_t px, std::int64_t py) {
    if (px < 0 || py < 0 || px >= image.width || py >= image.height) return false;
    const std::int32_t f =
        source
            .pixel_faces[static_cast<std::size_t>(py) * image.width + static_cast<std::size_t>(px)];
    return f >= 0 && source.face_chart[static_cast<std::size_t>(f)] == source.chart;
  };
  for (std::uint32_t y = 0; y < height; ++y) {
    for (std::uint32_t x = 0; x < width; ++x) {
      const Eigen::Vector2d p = origin + Eigen::Vector2d(x, y) / scale;
      const double fx = std::floor(p.x()), fy = std::floor(p.y());
      VisiblePoint point{p, 0};
      for (int bit = 0; bit < 4; ++bit) {
        if (own(static_cast<std::int64_t>(fx) + (bit & 1),
                static_cast<std::int64_t>(fy) + (bit >> 1))) {
          point.mask = static_cast<std::uint8_t>(point.mask | (1 << bit));
        }
      }
      if (point.mask == 0) continue;
      const std::size_t i = static_cast<std::size_t>(y) * width + x;
      texels[i] = sample_visible(image, point), filled[i] = 1;
    }
  }
  for (std::uint32_t pass = 0; pass < passes; ++pass) {
    std::vector<std::uint8_t> next = filled;
    for (std::uint32_t y = 0; y < height; ++y) {
      for (std::uint32_t x = 0; x < width; ++x) {
        const std::size_t i = static_cast<std::size_t>(y) * width + x;
        if (filled[i]) continue;
        Eigen::Vector3f sum = Eigen::Vector3f::Zero();
        int n = 0;
        if (x > 0 && filled[i - 1]) sum += texels[i - 1], ++n;
        if (x + 1 < width && filled[i + 1]) sum += texels[i + 1], ++n;
        if (y > 0 && filled[i - width]) sum += texels[i - width], ++n;
        if (y + 1 < height && filled[i + width]) sum += texels[i + width], ++n;
        if (n > 0) texels[i] = sum / static_cast<float>(n), next[i] = 1;
      }
    }
    filled.swap(next);
  }
  for (std::uint32_t y = 0; y < height; ++y) {
    for (std::uint32_t x = 0; x < width; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * width + x;
      if (filled[i]) continue;
      const Eigen::Vector2d p = origin + Eigen::Vector2d(x, y) / scale;
      texels[i] = sample_rgb(image, p.x(), p.y());
    }
  }
  return texels;
}

}  // namespace cloudforge::rgbd::detail
