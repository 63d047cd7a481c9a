#pragma once
// A regular 3D grid of scalar samples (a signed distance, a density), the input of iso-surface
// extraction. NaN marks an unknown sample.
#include <array>
#include <cstddef>
#include <functional>
#include <vector>

#include <Eigen/Core>

namespace cloudforge {

struct ScalarGrid {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  // metres: position of sample (0, 0, 0)
  double voxel_size = 1;                             // metres between neighbouring samples (> 0)
  std::array<std::size_t, 3> dims{0, 0, 0};          // samples along x, y, z
  std::vector<float> values;  // dims[0] * dims[1] * dims[2], x fastest; NaN = unknown

  std::size_t size() const { return dims[0] * dims[1] * dims[2]; }
  std::size_t index(std::size_t x, std::size_t y, std::size_t z) const {
    return x + dims[0] * (y + dims[1] * z);
  }
  float at(std::size_t x, std::size_t y, std::size_t z) const { return values[index(x, y, z)]; }
  Eigen::Vector3d position(std::size_t x, std::size_t y, std::size_t z) const {
    return origin + voxel_size * Eigen::Vector3d(static_cast<double>(x), static_cast<double>(y),
                                                 static_cast<double>(z));
  }
  // Throws InvalidArgument (naming the field) for a non-finite origin, a voxel size that is not
  // finite and > 0, or values.size() != the product of dims (or a product that overflows).
  void validate() const;
};

// A grid of `dims` samples from `origin`, `voxel_size` apart, sample (x, y, z) = f(its position).
// f is called once per sample, concurrently from several threads (it must be safe to); the
// result is the same whatever the thread count. Throws InvalidArgument as ScalarGrid::validate.
ScalarGrid sample_scalar_grid(const Eigen::Vector3d& origin, double voxel_size,
                              const std::array<std::size_t, 3>& dims,
                              const std::function<double(const Eigen::Vector3d&)>& f);

}  // namespace cloudforge
