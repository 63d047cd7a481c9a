// TsdfVolume's options, lifetime and bookkeeping (integration: tsdf_integrate.cpp, extraction:
// tsdf_extract.cpp).
#include "cloudforge/rgbd/tsdf_volume.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "cloudforge/core/error.hpp"
#include "rgbd/tsdf_store.hpp"

namespace cloudforge {
namespace {

void check_options(const TsdfOptions& o) {
  if (!std::isfinite(o.voxel_length) || !(o.voxel_length > 0)) {
    throw InvalidArgument("voxel_length", "must be finite and > 0 (metres)");
  }
  if (!std::isfinite(o.sdf_trunc) || !(o.sdf_trunc >= o.voxel_length)) {
    throw InvalidArgument("sdf_trunc", "must be finite and >= voxel_length (metres)");
  }
  if (o.depth_scale && (!std::isfinite(*o.depth_scale) || !(*o.depth_scale > 0))) {
    throw InvalidArgument("depth_scale", "must be finite and > 0 (metres per depth unit)");
  }
  if (!std::isfinite(o.max_depth) || o.max_depth < 0) {
    throw InvalidArgument("max_depth", "must be finite and >= 0 (metres; 0 = no limit)");
  }
  if (o.allocation_stride < 1 || o.allocation_stride > 64) {
    throw InvalidArgument("allocation_stride", "must be in [1, 64] pixels");
  }
  // Block coordinates are 32-bit: keep voxel indices of any plausible scene in range.
  if (o.voxel_length < 1e-6) throw InvalidArgument("voxel_length", "must be >= 1e-6 metres");
}

}  // namespace

std::vector<std::uint32_t> TsdfVolume::Store::sorted_order() const {
  std::vector<std::uint32_t> order(keys.size());
  std::iota(order.begin(), order.end(), 0U);
  std::sort(order.begin(), order.end(),
            [&](std::uint32_t a, std::uint32_t b) { return keys[a] < keys[b]; });
  return order;
}

TsdfVolume::TsdfVolume(const TsdfOptions& options)
    : options_(options), store_(std::make_unique<Store>()) {
  check_options(options_);
}

TsdfVolume::~TsdfVolume() = default;
TsdfVolume::TsdfVolume(TsdfVolume&&) noexcept = default;
TsdfVolume& TsdfVolume::operator=(TsdfVolume&&) noexcept = default;

std::size_t TsdfVolume::block_count() const {
  return store_->blocks.size();
}

std::size_t TsdfVolume::memory_bytes() const {
  const std::size_t per_block = sizeof(rgbd::detail::Block) +
                                (options_.with_color ? rgbd::detail::kVoxels * sizeof(Rgb8) : 0) +
                                sizeof(rgbd::detail::BlockKey) +
                                sizeof(void*);  // the block, its key, its pointer
  // A hash node holds the key, the index and a next pointer; a bucket is one pointer.
  const std::size_t per_entry = sizeof(rgbd::detail::BlockKey) + 2 * sizeof(void*);
  return store_->blocks.size() * (per_block + per_entry) +
         store_->index.bucket_count() * sizeof(void*);
}

}  // namespace cloudforge
