#pragma once
// A voxel hash grid: the finite points of a cloud bucketed by integer voxel key, built once by a
// parallel radix sort (no hash map of vectors), queried many times. Also the one definition of
// "which voxel holds a point" that voxel_downsample and uniform_sample use.
#include <compare>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "cloudforge/search/kdtree.hpp"

namespace cloudforge {

// Integer voxel coordinates. 64 bits per axis, so no extent/voxel-size ratio a float cloud can
// have overflows (PCL's 32-bit linear index does and then gives up); ordered lexicographically.
struct VoxelKey {
  std::int64_t x = 0, y = 0, z = 0;
  auto operator<=>(const VoxelKey&) const = default;
};

// The voxel lattice. Voxel (i, j, k) covers [origin + i*size, origin + (i+1)*size) on each axis.
struct VoxelLattice {
  float voxel_size = 0.01f;  // metres, edge of a cubic voxel; must be finite and > 0
  // metres; unset: PCL's lattice (origin 0, key = floor(p * (1.0f / size)) evaluated in float
  // exactly as PCL's VoxelGrid and UniformSampling do, so voxel counts equal PCL's bit for bit).
  // Set: key = floor((p - origin) / size) in double, the exact rule above.
  std::optional<Eigen::Vector3f> origin;

  // Throws InvalidArgument("voxel_size" / "origin") for a bad lattice.
  void validate() const;
};

// floor((point - origin) / voxel_size) per axis, computed in double. Throws InvalidArgument for a
// non-finite point, a voxel_size that is not finite and > 0, or a key beyond +-2^62.
VoxelKey voxel_key(const Eigen::Vector3f& point, float voxel_size,
                   const Eigen::Vector3f& origin = Eigen::Vector3f::Zero());
// PCL's key: floor(point * (1.0f / voxel_size)) with the product rounded to float, as PCL 1.13
// computes it. Differs from voxel_key(point, size, 0) only for points within float rounding of a
// voxel boundary: 0.05% of the table scene's points at 1 cm (3 voxels fewer), but most points of
// a cloud whose coordinates are multiples of the leaf. Same throws.
VoxelKey pcl_voxel_key(const Eigen::Vector3f& point, float voxel_size);
// The key under `lattice`: pcl_voxel_key when its origin is unset, voxel_key otherwise.
VoxelKey voxel_key(const Eigen::Vector3f& point, const VoxelLattice& lattice);

// The finite points of a cloud grouped by voxel. Voxels are numbered 0..voxel_count()-1 in
// ascending key order; the points of a voxel are listed in ascending index order.
//
// Build: O(n) (a parallel LSD radix sort of packed keys). Extra memory while building: 16 bytes per
// point (a 64-bit word holding key and index, plus the sort's second buffer) when the number of
// voxels in the bounding box times the point count fits 64 bits (e.g. 5M points in a box of
// 12000^3 voxels); otherwise 32 bytes per point. The grid keeps 4 bytes per point and 28 bytes per
// voxel. Queries are thread-safe. The points must outlive the grid.
class VoxelHashGrid {
 public:
  // Throws InvalidArgument for a bad lattice, 2^32 - 1 points or more, or keys beyond +-2^62.
  VoxelHashGrid(std::span<const Eigen::Vector3f> points, const VoxelLattice& lattice);
  ~VoxelHashGrid();
  VoxelHashGrid(VoxelHashGrid&&) noexcept;
  VoxelHashGrid& operator=(VoxelHashGrid&&) noexcept;

  const VoxelLattice& lattice() const { return lattice_; }
  std::size_t voxel_count() const { return keys_.size(); }
  // Number of indexed (finite) points.
  std::size_t point_count() const { return order_.size(); }

  // Keys of the non-empty voxels, ascending.
  std::span<const VoxelKey> keys() const { return keys_; }
  const VoxelKey& key(std::size_t voxel) const { return keys_[voxel]; }
  // Indices of the points in voxel number `voxel`, ascending.
  std::span<const std::uint32_t> points_of(std::size_t voxel) const {
    return {order_.data() + offsets_[voxel], offsets_[voxel + 1] - offsets_[voxel]};
  }
  // The voxel number of `key`, or nullopt when that voxel is empty. O(log voxels).
  std::optional<std::size_t> find(const VoxelKey& key) const;
  // Indices of the points in voxel `key` (empty when it holds none). O(log voxels).
  std::span<const std::uint32_t> points_in(const VoxelKey& key) const;

  // Calls f(const VoxelKey&, std::span<const std::uint32_t> indices) for every non-empty voxel in
  // ascending key order.
  template <typename F>
  void for_each_voxel(F&& f) const {
    for (std::size_t v = 0; v < keys_.size(); ++v) f(keys_[v], points_of(v));
  }

  // The compressed-row view: voxel v holds order()[offsets()[v] .. offsets()[v + 1]).
  std::span<const std::uint32_t> order() const { return order_; }
  std::span<const std::uint32_t> offsets() const { return offsets_; }

  // Every indexed point within `radius` (metres, inclusive) of `query`, nearest first, ties by
  // index, exactly as KdTree::search(query, Neighborhood::within(radius)) reports them. Visits the
  // voxels that meet the cube [query - radius, query + radius] (at most 8 when radius <
  // voxel_size / 2, the classic 27 when radius < voxel_size): one binary search per (x, y) column
  // of voxels plus the points visited. Throws InvalidArgument unless radius is finite and > 0.
  void radius_search(const Eigen::Vector3f& query, float radius, std::vector<Neighbor>& out) const;

 private:
  struct Storage;  // the arrays (huge-page friendly, so defined in the .cpp)
  std::span<const Eigen::Vector3f> points_;
  VoxelLattice lattice_;
  std::unique_ptr<Storage> storage_;
  std::span<const VoxelKey> keys_;
  std::span<const std::uint32_t> offsets_;
  std::span<const std::uint32_t> order_;
  Eigen::Vector3f min_{0, 0, 0}, max_{0, 0, 0};  // bounding box of the finite points
};

}  // namespace cloudforge
