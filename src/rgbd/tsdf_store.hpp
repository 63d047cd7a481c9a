#pragma once
// The TSDF volume's storage: blocks of 8^3 voxels (struct of arrays) in a hash map keyed by
// integer block coordinates. Blocks are appended in allocation order; outputs walk them in
// sorted key order so they never depend on it.
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <unordered_map>
#include <vector>

#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/rgbd/tsdf_volume.hpp"

namespace cloudforge::rgbd::detail {

inline constexpr int kSide = TsdfVolume::kBlockSide;
inline constexpr int kVoxels = kSide * kSide * kSide;

struct BlockKey {
  std::int32_t x = 0, y = 0, z = 0;
  bool operator==(const BlockKey&) const = default;
  auto operator<=>(const BlockKey&) const = default;
};

struct BlockKeyHash {
  std::size_t operator()(const BlockKey& k) const {
    // The large primes of Teschner et al.'s spatial hash.
    return (static_cast<std::size_t>(static_cast<std::uint32_t>(k.x)) * 73856093U) ^
           (static_cast<std::size_t>(static_cast<std::uint32_t>(k.y)) * 19349663U) ^
           (static_cast<std::size_t>(static_cast<std::uint32_t>(k.z)) * 83492791U);
  }
};

// Voxel (x, y, z) of a block, x fastest.
inline constexpr int voxel_index(int x, int y, int z) {
  return x + kSide * (y + kSide * z);
}

struct Block {
  std::array<float, kVoxels> tsdf{};
  std::array<float, kVoxels> weight{};  // 0 = never observed
  std::vector<Rgb8> colour;             // kVoxels when the volume keeps colour, else empty
};

}  // namespace cloudforge::rgbd::detail

namespace cloudforge {

struct TsdfVolume::Store {
  std::unordered_map<rgbd::detail::BlockKey, std::uint32_t, rgbd::detail::BlockKeyHash> index;
  std::vector<rgbd::detail::BlockKey> keys;  // per block
  std::vector<std::unique_ptr<rgbd::detail::Block>> blocks;

  const rgbd::detail::Block* find(const rgbd::detail::BlockKey& key) const {
    const auto it = index.find(key);
    return it == index.end() ? nullptr : blocks[it->second].get();
  }
  // The block indices in ascending key order.
  std::vector<std::uint32_t> sorted_order() const;
};

}  // namespace cloudforge
