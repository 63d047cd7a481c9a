// Hole filling of an organized cloud's depth, growing inward from the valid pixels.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <queue>
#include <string>
#include <vector>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/filters/organized_depth.hpp"
#include "filters/organized_depth_common.hpp"

namespace cloudforge {
namespace {

constexpr std::uint32_t kNoHole = std::numeric_limits<std::uint32_t>::max();

// The 4-neighbours of pixel i in ascending index order (up, left, right, down); returns how many.
int four_neighbors(std::size_t i, std::size_t width, std::size_t height, std::size_t (&out)[4]) {
  const std::size_t r = i / width, c = i % width;
  int n = 0;
  if (r > 0) out[n++] = i - width;
  if (c > 0) out[n++] = i - 1;
  if (c + 1 < width) out[n++] = i + 1;
  if (r + 1 < height) out[n++] = i + width;
  return n;
}

// 4-connected regions of non-finite pixels, each listed in ascending pixel order, regions in order
// of their lowest pixel. O(pixels).
std::vector<std::vector<std::size_t>> find_holes(const PointCloud& cloud,
                                                 std::vector<std::uint32_t>& hole_of) {
  const std::size_t w = cloud.width, h = cloud.height, n = cloud.size();
  hole_of.assign(n, kNoHole);
  std::vector<std::vector<std::size_t>> holes;
  std::vector<std::size_t> stack;
  for (std::size_t seed = 0; seed < n; ++seed) {
    if (is_finite(cloud.points[seed]) || hole_of[seed] != kNoHole) continue;
    const auto id = static_cast<std::uint32_t>(holes.size());
    std::vector<std::size_t>& hole = holes.emplace_back();
    hole_of[seed] = id;
    stack.assign(1, seed);
    while (!stack.empty()) {
      const std::size_t p = stack.back();
      stack.pop_back();
      hole.push_back(p);
      std::size_t nb[4];
      const int k = four_neighbors(p, w, h, nb);
      for (int j = 0; j < k; ++j) {
        if (!is_finite(cloud.points[nb[j]]) && hole_of[nb[j]] == kNoHole) {
          hole_of[nb[j]] = id;
          stack.push_back(nb[j]);
        }
      }
    }
    std::sort(hole.begin(), hole.end());
  }
  return holes;
}

struct Filled {
  std::size_t pixel;
  std::size_t source;  // the neighbour whose attributes the new point copies
  double depth;
};

// A queue entry: pixels with more valid 4-neighbours first, then lower pixel index.
struct Entry {
  int count;
  std::size_t pixel;
  bool operator<(const Entry& o) const {
    return count != o.count ? count < o.count : pixel > o.pixel;
  }
};

// Fills hole number `id`; depth, step and count are shared arrays of which only this hole's
// pixels are written (their other 4-neighbours are only read), so holes run in parallel.
std::vector<Filled> fill_hole(const std::vector<std::size_t>& hole, std::uint32_t id,
                              const std::vector<std::uint32_t>& hole_of, std::size_t width,
                              std::size_t height, const FillDepthHolesOptions& options,
                              std::vector<double>& depth, std::vector<std::uint32_t>& step,
                              std::vector<std::uint8_t>& count) {
  const std::size_t max_iterations = options.max_iterations;
  // The depth neighbour n of p offers: its own, or extrapolated one pixel on from the pixel beyond
  // it in inverse depth (affine in the pixel coordinates on a plane, so exact there).
  const auto offered = [&](std::size_t p, std::size_t n) {
    const double zn = depth[n];
    if (!options.extrapolate) return zn;
    std::size_t beyond = 0;
    if (n + width == p) {
      if (n < width) return zn;
      beyond = n - width;
    } else if (n == p + width) {
      if (n + width >= width * height) return zn;
      beyond = n + width;
    } else if (n + 1 == p) {
      if (n % width == 0) return zn;
      beyond = n - 1;
    } else {
      if (n % width + 1 == width) return zn;
      beyond = n + 1;
    }
    if (std::isnan(depth[beyond])) return zn;
    const double inverse = 2 / zn - 1 / depth[beyond];
    return inverse > 0 ? 1 / inverse : zn;
  };
  std::priority_queue<Entry> queue;
  std::size_t nb[4];
  for (std::size_t p : hole) {
    const int k = four_neighbors(p, width, height, nb);
    int valid = 0;
    for (int j = 0; j < k; ++j) valid += std::isnan(depth[nb[j]]) ? 0 : 1;
    count[p] = static_cast<std::uint8_t>(valid);
    if (valid > 0) queue.push({valid, p});
  }
  std::vector<Filled> filled;
  while (!queue.empty()) {
    const Entry e = queue.top();
    queue.pop();
    const std::size_t p = e.pixel;
    if (!std::isnan(depth[p]) || e.count != count[p]) continue;  // filled, or a stale entry
    const int k = four_neighbors(p, width, height, nb);
    double sum = 0;
    int used = 0;
    std::uint32_t lowest_step = std::numeric_limits<std::uint32_t>::max();
    for (int j = 0; j < k; ++j) {
      if (std::isnan(depth[nb[j]])) continue;
      sum += offered(p, nb[j]);
      ++used;
      lowest_step = std::min(lowest_step, step[nb[j]]);
    }
    const std::uint32_t my_step = lowest_step + 1;
    // Too far inward; a later neighbour with a lower step pushes the pixel again.
    if (max_iterations != 0 && my_step > max_iterations) continue;
    const double z = sum / used;
    std::size_t source = 0;
    double nearest = std::numeric_limits<double>::infinity();
    for (int j = 0; j < k; ++j) {
      if (std::isnan(depth[nb[j]])) continue;
      const double gap = std::abs(depth[nb[j]] - z);
      if (gap < nearest) nearest = gap, source = nb[j];
    }
    depth[p] = z;
    step[p] = my_step;
    filled.push_back({p, source, z});
    for (int j = 0; j < k; ++j) {
      const std::size_t q = nb[j];
      // Not a finished pixel of this hole (a finite point behind the sensor belongs to none).
      if (!std::isnan(depth[q]) || hole_of[q] != id) continue;
      ++count[q];
      queue.push({count[q], q});
    }
  }
  return filled;
}

// Copies every attribute but the position of point `from` to point `to`.
void copy_attributes(PointCloud& cloud, std::size_t from, std::size_t to) {
  if (cloud.has_normals()) cloud.normals[to] = cloud.normals[from];
  if (cloud.has_colors()) cloud.colors[to] = cloud.colors[from];
  if (cloud.has_intensity()) cloud.intensity[to] = cloud.intensity[from];
  for (auto& entry : cloud.extra) {
    Attribute& a = entry.attribute;
    const std::size_t stride = a.element_stride();
    std::memcpy(a.bytes.data() + to * stride, a.bytes.data() + from * stride, stride);
  }
}

PinholeIntrinsics checked_intrinsics(const PointCloud& cloud, const PinholeIntrinsics& k) {
  k.validate();
  if ((k.width != 0 || k.height != 0) && (k.width != cloud.width || k.height != cloud.height)) {
    throw InvalidArgument("intrinsics", "are for " + std::to_string(k.width) + "x" +
                                            std::to_string(k.height) + " pixels but the cloud is " +
                                            std::to_string(cloud.width) + "x" +
                                            std::to_string(cloud.height));
  }
  if (!std::isfinite(k.cx) || !std::isfinite(k.cy) || !std::isfinite(k.fx) ||
      !std::isfinite(k.fy)) {
    throw InvalidArgument("intrinsics", "must be finite");
  }
  return k;
}

}  // namespace

FillDepthHolesResult fill_depth_holes(const PointCloud& cloud,
                                      const FillDepthHolesOptions& options) {
  filters::detail::require_organized(cloud);
  FillDepthHolesResult result;
  if (options.intrinsics) result.intrinsics = checked_intrinsics(cloud, *options.intrinsics);
  result.cloud = cloud;
  const std::size_t width = cloud.width, height = cloud.height;
  const filters::detail::SensorFrame frame = filters::detail::SensorFrame::of(cloud);
  std::vector<double> depth = filters::detail::pixel_depths(cloud, frame);
  std::vector<std::uint32_t> hole_of;
  const std::vector<std::vector<std::size_t>> holes = find_holes(cloud, hole_of);
  result.holes = holes.size();

  // Holes that will be worked on: small enough and touching a valid pixel.
  std::vector<std::size_t> work;
  for (std::size_t h = 0; h < holes.size(); ++h) {
    if (options.max_hole_size != 0 && holes[h].size() > options.max_hole_size) {
      ++result.holes_too_large;
      continue;
    }
    work.push_back(h);
  }
  if (work.empty()) return result;
  if (!options.intrinsics) result.intrinsics = estimate_pinhole_intrinsics(cloud);
  const PinholeIntrinsics& k = result.intrinsics;

  std::vector<std::uint32_t> step(cloud.size(), 0);
  std::vector<std::uint8_t> count(cloud.size(), 0);
  std::vector<std::vector<Filled>> filled(work.size());
  PointCloud& out = result.cloud;
  parallel_for(work.size(), 1, [&](std::size_t b, std::size_t e) {
    for (std::size_t w = b; w < e; ++w) {
      const auto id = static_cast<std::uint32_t>(work[w]);
      filled[w] = fill_hole(holes[id], id, hole_of, width, height, options, depth, step, count);
      // In fill order, so a source filled earlier already holds its copied attributes.
      for (const Filled& f : filled[w]) {
        copy_attributes(out, f.source, f.pixel);
        const double u = double(f.pixel % width), v = double(f.pixel / width);
        out.points[f.pixel] = frame.to_cloud(k.unproject(u, v, f.depth));
      }
    }
  });
  for (const auto& list : filled) {
    result.filled += list.size();
    for (const Filled& f : list) result.fill_order.push_back(f.pixel);
  }
  return result;
}

}  // namespace cloudforge
