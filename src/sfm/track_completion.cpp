// Track completion and merging over a merged model, pair by pair in input order (deterministic).
#include "sfm/track_completion.hpp"

#include <algorithm>

#include "cloudforge/sfm/camera_models.hpp"
#include "cloudforge/sfm/two_view.hpp"
#include "sfm/mapper_state.hpp"

namespace cloudforge::sfm_detail {
namespace {

bool reprojects(const SfmReconstruction& m, const Eigen::Vector3d& x, const SfmObservation& o,
                double max_error) {
  const SfmImage& image = m.images[o.image];
  const SfmCamera& camera = m.cameras[image.camera];
  const Eigen::Vector3d c = image.pose.to_camera(x);
  if (c.z() <= 0) return false;
  const double limit = scaled_max_error(max_error, camera.width, camera.height);
  return (camera_project(camera, c) - image.points[o.keypoint]).norm() <= limit;
}

bool sees_image(const SfmPoint& p, std::uint32_t image) {
  return std::any_of(p.track.begin(), p.track.end(),
                     [image](const SfmObservation& o) { return o.image == image; });
}

void add(SfmReconstruction& m, std::uint32_t point, const SfmObservation& o) {
  m.points[point].track.push_back(o);
  m.images[o.image].point3d[o.keypoint] = point;
}

// Moves `from`'s observations into `into` when all reproject from `into`'s position and no image
// would see the point twice.
bool merge_points(SfmReconstruction& m, std::uint32_t into, std::uint32_t from, double max_error) {
  const SfmPoint& a = m.points[into];
  const SfmPoint& b = m.points[from];
  for (const SfmObservation& o : b.track) {
    if (sees_image(a, o.image) || !reprojects(m, a.position, o, max_error)) return false;
  }
  for (const SfmObservation& o : a.track) {
    if (!reprojects(m, b.position, o, max_error)) return false;
  }
  std::vector<SfmObservation> moved = std::move(m.points[from].track);
  m.points[from].track.clear();
  for (const SfmObservation& o : moved) add(m, into, o);
  return true;
}

}  // namespace

TrackCompletionCounts complete_tracks(SfmReconstruction& m, std::span<const SfmVerifiedPair> pairs,
                                      double max_error) {
  TrackCompletionCounts counts;
  for (SfmImage& image : m.images) {
    if (image.registered && image.point3d.size() != image.points.size()) {
      image.point3d.assign(image.points.size(), kInvalidId);
    }
  }
  for (const SfmVerifiedPair& pair : pairs) {
    if (!m.images[pair.image_a].registered || !m.images[pair.image_b].registered) continue;
    for (const KeypointMatch& k : pair.matches) {
      const SfmObservation oa{pair.image_a, k.a}, ob{pair.image_b, k.b};
      const std::uint32_t pa = m.images[oa.image].point3d[oa.keypoint];
      const std::uint32_t pb = m.images[ob.image].point3d[ob.keypoint];
      if (pa != kInvalidId && pb == kInvalidId) {
        if (!sees_image(m.points[pa], ob.image) &&
            reprojects(m, m.points[pa].position, ob, max_error)) {
          add(m, pa, ob);
          ++counts.observations_added;
        }
      } else if (pb != kInvalidId && pa == kInvalidId) {
        if (!sees_image(m.points[pb], oa.image) &&
            reprojects(m, m.points[pb].position, oa, max_error)) {
          add(m, pb, oa);
          ++counts.observations_added;
        }
      } else if (pa != kInvalidId && pa != pb) {
        const std::uint32_t into = std::min(pa, pb), from = std::max(pa, pb);
        counts.points_merged += merge_points(m, into, from, max_error);
      }
    }
  }
  for (SfmPoint& p : m.points) {
    std::sort(p.track.begin(), p.track.end(), [](const auto& a, const auto& b) {
      return a.image != b.image ? a.image < b.image : a.keypoint < b.keypoint;
    });
  }
  compact_points(m);
  return counts;
}

}  // namespace cloudforge::sfm_detail
