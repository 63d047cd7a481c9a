#pragma once
// The incremental mapper's working state and steps (private to src/sfm).
#include <cstdint>
#include <string>
#include <vector>

#include "cloudforge/sfm/incremental_mapper.hpp"

namespace cloudforge::sfm_detail {

// One model under construction. Points whose track is empty are deleted (compacted at the end).
struct MapperState {
  const SfmMapperInput& input;
  const SfmMapperOptions& options;
  std::vector<std::vector<SfmObservation>> tracks;   // build_tracks(input)
  std::vector<std::vector<std::uint32_t>> track_of;  // [image][keypoint]: track or kInvalidId
  std::vector<std::uint32_t> point_of_track;         // model point or kInvalidId
  SfmReconstruction model;
  std::uint32_t init_a = kInvalidId, init_b = kInvalidId;

  MapperState(const SfmMapperInput& in, const SfmMapperOptions& opt,
              std::vector<std::vector<SfmObservation>> all_tracks);
  // Empties the model (every image unregistered, no points).
  void reset();
  double max_error(std::uint32_t image) const;  // pixels, scaled to the image's camera
  std::size_t registered() const;
};

// Adds observation (image, keypoint) to point p and links it.
void add_observation(MapperState& s, std::uint32_t p, SfmObservation o);
// Removes every observation of point p (the point is then deleted).
void delete_point(MapperState& s, std::uint32_t p);
// Triangulates the tracks with at least two registered observations and no point yet (only those
// seeing `image` when image != kInvalidId); also adds the registered images' keypoints of
// existing points' tracks that reproject well. Returns the number of new points.
std::size_t triangulate_tracks(MapperState& s, std::uint32_t image);
// Drops observations with a large reprojection error or negative depth and points left with
// fewer than two views or a small triangulation angle. `points` empty: all. Returns the number
// of observations removed.
std::size_t filter_points(MapperState& s, const std::vector<std::uint32_t>& points);
// Local BA around `image` (intrinsics fixed), then filtering of its points.
void local_bundle_adjustment(MapperState& s, std::uint32_t image);
// Global BA (intrinsics refined when enough images and asked for), then filtering.
void global_bundle_adjustment(MapperState& s);
// Points deleted are removed and indices compacted; images' point3d rebuilt.
void compact_points(SfmReconstruction& model);

}  // namespace cloudforge::sfm_detail
