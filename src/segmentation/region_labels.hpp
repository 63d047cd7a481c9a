#pragma once
// Turns a region number per point (as grown) into the public result: regions outside the size
// limits dropped, the others renumbered in their order.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "cloudforge/segmentation/cluster_labels.hpp"

namespace cloudforge::segmentation::detail {

// region[i]: point i's region in [0, regions) or -1. Regions outside [min_size, max_size] (and
// empty ones) are dropped; the rest keep their relative order.
Clusters keep_regions(const std::vector<std::int32_t>& region, std::size_t regions,
                      std::size_t min_size, std::size_t max_size);

}  // namespace cloudforge::segmentation::detail
