#include "cloudforge/core/point_cloud.hpp"

#include <cstring>
#include <limits>
#include <string>

#include "cloudforge/core/error.hpp"

namespace cloudforge {
namespace {

template <typename T>
bool bitwise_equal(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

template <typename T>
std::vector<T> pick(const std::vector<T>& values, std::span<const std::size_t> indices) {
  std::vector<T> out;
  if (values.empty()) return out;
  out.reserve(indices.size());
  for (std::size_t i : indices) out.push_back(values[i]);
  return out;
}

void check_size(const char* name, std::size_t size, std::size_t points) {
  if (size != 0 && size != points) {
    throw InvalidArgument(name, "has " + std::to_string(size) + " entries but the cloud has " +
                                    std::to_string(points) + " points");
  }
}

}  // namespace

void PointCloud::set_unorganized() {
  width = static_cast<std::uint32_t>(points.size());
  height = 1;
}

void PointCloud::resize(std::size_t n) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  points.resize(n, Eigen::Vector3f::Constant(nan));
  if (!normals.empty()) normals.resize(n, Eigen::Vector3f::Constant(nan));
  if (!colors.empty()) colors.resize(n);
  if (!intensity.empty()) intensity.resize(n, 0.0f);
  extra.resize(n);
}

PointCloud PointCloud::select(std::span<const std::size_t> indices) const {
  PointCloud out;
  out.points = pick(points, indices);
  out.normals = pick(normals, indices);
  out.colors = pick(colors, indices);
  out.intensity = pick(intensity, indices);
  out.extra = extra;
  out.extra.select(indices);
  out.sensor_pose = sensor_pose;
  out.origin = origin;
  out.set_unorganized();
  return out;
}

void PointCloud::validate() const {
  check_size("normals", normals.size(), points.size());
  check_size("colors", colors.size(), points.size());
  check_size("intensity", intensity.size(), points.size());
  for (const auto& entry : extra) {
    check_size(entry.name.c_str(), entry.attribute.element_count(), points.size());
  }
  if (height > 1 && static_cast<std::size_t>(width) * height != points.size()) {
    throw InvalidArgument("width*height", std::to_string(width) + "x" + std::to_string(height) +
                                              " does not match " + std::to_string(points.size()) +
                                              " points");
  }
}

bool PointCloud::identical_to(const PointCloud& other) const {
  return bitwise_equal(points, other.points) && bitwise_equal(normals, other.normals) &&
         colors == other.colors && bitwise_equal(intensity, other.intensity) &&
         extra == other.extra && width == other.width && height == other.height &&
         sensor_pose.matrix() == other.sensor_pose.matrix() && origin == other.origin;
}

std::size_t count_finite(const PointCloud& cloud) {
  std::size_t n = 0;
  for (const auto& p : cloud.points) n += is_finite(p) ? 1 : 0;
  return n;
}

}  // namespace cloudforge
