#include "segmentation/region_labels.hpp"

namespace cloudforge::segmentation::detail {

Clusters keep_regions(const std::vector<std::int32_t>& region, std::size_t regions,
                      std::size_t min_size, std::size_t max_size) {
  std::vector<std::size_t> count(regions, 0);
  for (const std::int32_t r : region) {
    if (r >= 0) ++count[static_cast<std::size_t>(r)];
  }
  std::vector<std::int32_t> renumber(regions, -1);
  Clusters result;
  std::int32_t next = 0;
  for (std::size_t r = 0; r < regions; ++r) {
    if (count[r] == 0) continue;
    if (count[r] < min_size || count[r] > max_size) {
      ++result.dropped;
    } else {
      renumber[r] = next++;
    }
  }
  result.labels.assign(region.size(), -1);
  result.indices.resize(static_cast<std::size_t>(next));
  for (std::size_t i = 0; i < region.size(); ++i) {
    if (region[i] < 0) continue;
    const std::int32_t l = renumber[static_cast<std::size_t>(region[i])];
    result.labels[i] = l;
    if (l >= 0) result.indices[static_cast<std::size_t>(l)].push_back(i);
  }
  return result;
}

}  // namespace cloudforge::segmentation::detail
