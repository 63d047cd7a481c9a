#pragma once
// Private to sfm/: after sub-models are merged, the verified matches between images of different
// groups become observations again: a keypoint matched to a point's keypoint joins that point when
// it reprojects within the error, and two points linked by a match become one when each
// reprojects within the error in the other's images (COLMAP's track completion and merging).
#include <span>

#include "cloudforge/sfm/incremental_mapper.hpp"

namespace cloudforge::sfm_detail {

struct TrackCompletionCounts {
  std::size_t observations_added = 0, points_merged = 0;
};

// `max_error`: pixels at a 3072-pixel image side (scaled per image as the mapper's). Points left
// without observations are removed and the indices compacted.
TrackCompletionCounts complete_tracks(SfmReconstruction& model,
                                      std::span<const SfmVerifiedPair> pairs, double max_error);

}  // namespace cloudforge::sfm_detail
