#include <algorithm>
#include <iterator>
#include <numeric>
#include <string>

#include "cloudforge/core/error.hpp"
#include "cloudforge/sfm/camera_models.hpp"
#include "cloudforge/sfm/incremental_mapper.hpp"

namespace cloudforge {
namespace {

std::size_t find_root(std::vector<std::size_t>& parent, std::size_t x) {
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];
    x = parent[x];
  }
  return x;
}

}  // namespace

std::vector<std::vector<SfmObservation>> build_tracks(const SfmMapperInput& input) {
  // One node per keypoint: offset[image] + keypoint.
  std::vector<std::size_t> offset(input.images.size() + 1, 0);
  for (std::size_t i = 0; i < input.images.size(); ++i) {
    offset[i + 1] = offset[i] + input.images[i].points.size();
  }
  std::vector<std::size_t> parent(offset.back());
  std::iota(parent.begin(), parent.end(), std::size_t{0});
  // The images each component holds (sorted), kept at its root.
  std::vector<std::vector<std::uint32_t>> images(parent.size());
  for (std::uint32_t i = 0; i < input.images.size(); ++i) {
    for (std::size_t node = offset[i]; node < offset[i + 1]; ++node) images[node] = {i};
  }
  for (const SfmVerifiedPair& pair : input.pairs) {
    if (pair.image_a >= input.images.size() || pair.image_b >= input.images.size() ||
        pair.image_a == pair.image_b) {
      throw InvalidArgument("pairs", "image pair (" + std::to_string(pair.image_a) + ", " +
                                         std::to_string(pair.image_b) + ") is out of range");
    }
    const std::size_t na = input.images[pair.image_a].points.size();
    const std::size_t nb = input.images[pair.image_b].points.size();
    for (const KeypointMatch& m : pair.matches) {
      if (m.a >= na || m.b >= nb) {
        throw InvalidArgument("pairs", "keypoint index out of range in pair (" +
                                           std::to_string(pair.image_a) + ", " +
                                           std::to_string(pair.image_b) + ")");
      }
    }
  }
  // Pairs with more matches first (stronger evidence), then in input order.
  std::vector<std::size_t> order(input.pairs.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
    return input.pairs[x].matches.size() > input.pairs[y].matches.size();
  });
  for (std::size_t k : order) {
    const SfmVerifiedPair& pair = input.pairs[k];
    for (const KeypointMatch& m : pair.matches) {
      const std::size_t ra = find_root(parent, offset[pair.image_a] + m.a);
      const std::size_t rb = find_root(parent, offset[pair.image_b] + m.b);
      if (ra == rb) continue;
      // A union that would give one track two keypoints of an image is refused (a wrong match).
      std::vector<std::uint32_t> merged;
      std::set_union(images[ra].begin(), images[ra].end(), images[rb].begin(), images[rb].end(),
                     std::back_inserter(merged));
      if (merged.size() != images[ra].size() + images[rb].size()) continue;
      // The smaller root wins, so components do not depend on the union order.
      const std::size_t root = std::min(ra, rb), other = std::max(ra, rb);
      parent[other] = root;
      images[root] = std::move(merged);
      images[other].clear();
    }
  }
  // Gather components in node order (= sorted by (image, keypoint)); singletons are skipped.
  std::vector<std::size_t> track_of(parent.size(), SIZE_MAX);
  std::vector<std::vector<SfmObservation>> tracks;
  std::vector<std::size_t> size(parent.size(), 0);
  for (std::size_t node = 0; node < parent.size(); ++node) ++size[find_root(parent, node)];
  for (std::uint32_t image = 0; image < input.images.size(); ++image) {
    for (std::size_t k = 0; k < input.images[image].points.size(); ++k) {
      const std::size_t root = find_root(parent, offset[image] + k);
      if (size[root] < 2) continue;
      if (track_of[root] == SIZE_MAX) {
        track_of[root] = tracks.size();
        tracks.emplace_back();
      }
      tracks[track_of[root]].push_back({image, static_cast<std::uint32_t>(k)});
    }
  }
  return tracks;
}

SfmModelStats model_stats(const SfmReconstruction& model) {
  SfmModelStats s;
  for (const SfmImage& image : model.images) s.registered_images += image.registered;
  double sum = 0;
  for (const SfmPoint& p : model.points) {
    if (p.track.size() < 2) continue;
    ++s.points;
    for (const SfmObservation& o : p.track) {
      const SfmImage& image = model.images[o.image];
      const Eigen::Vector3d x = image.pose.to_camera(p.position);
      sum += (camera_project(model.cameras[image.camera], x) - image.points[o.keypoint]).norm();
      ++s.observations;
    }
  }
  if (s.observations > 0) s.mean_reprojection_error = sum / static_cast<double>(s.observations);
  if (s.points > 0) {
    s.mean_track_length = static_cast<double>(s.observations) / static_cast<double>(s.points);
  }
  return s;
}

}  // namespace cloudforge
