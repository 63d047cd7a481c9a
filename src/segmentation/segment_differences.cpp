#include "cloudforge/segmentation/segment_differences.hpp"

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/search/kdtree.hpp"
#include "segmentation/radius_pass.hpp"

namespace cloudforge {

SegmentDifferencesResult estimate_segment_differences(const PointCloud& a, const PointCloud& b,
                                                      const SegmentDifferencesOptions& options,
                                                      const Progress& progress) {
  const float distance = segmentation::detail::checked_radius(options.distance, "distance");
  if (count_finite(a) == 0) throw InvalidArgument("a", "has no finite point to compare");
  if (count_finite(b) == 0) throw InvalidArgument("b", "has no finite point to compare with");
  const KdTree tree(b.points);
  // The nearest point within the distance, if any: bounded, so far points cost little.
  const Neighborhood nearest = Neighborhood::hybrid(1, distance);
  std::vector<std::uint8_t> far(a.size(), 0);
  parallel_for(a.size(), 1024, [&](std::size_t begin, std::size_t end) {
    progress.check_cancelled();
    thread_local std::vector<Neighbor> found;
    for (std::size_t i = begin; i < end; ++i) {
      if (!a.points[i].allFinite()) continue;
      tree.search(a.points[i], nearest, found);
      far[i] = found.empty() ? 1 : 0;
    }
  });
  SegmentDifferencesResult result;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (far[i]) result.indices.push_back(i);
  }
  progress.update(1.0, "differences found");
  return result;
}

}  // namespace cloudforge
