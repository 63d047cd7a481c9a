#include "cloudforge/surface/scalar_grid.hpp"

#include <cmath>
#include <limits>
#include <string>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"

namespace cloudforge {
namespace {

// The sample count, or InvalidArgument when it overflows (or could not be addressed).
std::size_t checked_size(const std::array<std::size_t, 3>& dims) {
  std::size_t n = 1;
  for (std::size_t d : dims) {
    if (d != 0 && n > std::numeric_limits<std::size_t>::max() / 8 / d) {
      throw InvalidArgument("dims", "the sample count overflows");
    }
    n *= d;
  }
  return n;
}

}  // namespace

void ScalarGrid::validate() const {
  if (!origin.allFinite()) throw InvalidArgument("origin", "must be finite");
  if (!std::isfinite(voxel_size) || voxel_size <= 0) {
    throw InvalidArgument("voxel_size",
                          "must be finite and > 0, got " + std::to_string(voxel_size));
  }
  const std::size_t n = checked_size(dims);
  if (values.size() != n) {
    throw InvalidArgument("values", "holds " + std::to_string(values.size()) +
                                        " samples, dims say " + std::to_string(dims[0]) + " x " +
                                        std::to_string(dims[1]) + " x " + std::to_string(dims[2]) +
                                        " = " + std::to_string(n));
  }
}

ScalarGrid sample_scalar_grid(const Eigen::Vector3d& origin, double voxel_size,
                              const std::array<std::size_t, 3>& dims,
                              const std::function<double(const Eigen::Vector3d&)>& f) {
  ScalarGrid grid;
  grid.origin = origin;
  grid.voxel_size = voxel_size;
  grid.dims = dims;
  grid.values.resize(checked_size(dims));
  grid.validate();
  const std::size_t rows = dims[1] * dims[2];
  parallel_for(rows, 4, [&](std::size_t b, std::size_t e) {
    for (std::size_t r = b; r < e; ++r) {
      const std::size_t y = r % dims[1], z = r / dims[1];
      for (std::size_t x = 0; x < dims[0]; ++x) {
        grid.values[grid.index(x, y, z)] = static_cast<float>(f(grid.position(x, y, z)));
      }
    }
  });
  return grid;
}

}  // namespace cloudforge
