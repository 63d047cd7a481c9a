#include <algorithm>
#include <cmath>
#include <map>

#include "cloudforge/sfm/bundle_adjustment.hpp"
#include "cloudforge/sfm/camera_models.hpp"
#include "cloudforge/sfm/triangulation.hpp"
#include "sfm/mapper_state.hpp"

namespace cloudforge::sfm_detail {

MapperState::MapperState(const SfmMapperInput& in, const SfmMapperOptions& opt,
                         std::vector<std::vector<SfmObservation>> all_tracks)
    : input(in), options(opt), tracks(std::move(all_tracks)) {
  track_of.resize(input.images.size());
  for (std::size_t i = 0; i < input.images.size(); ++i) {
    track_of[i].assign(input.images[i].points.size(), kInvalidId);
  }
  for (std::size_t t = 0; t < tracks.size(); ++t) {
    for (const SfmObservation& o : tracks[t]) {
      track_of[o.image][o.keypoint] = static_cast<std::uint32_t>(t);
    }
  }
  reset();
}

void MapperState::reset() {
  model = SfmReconstruction{};
  model.cameras = input.cameras;
  model.images = input.images;
  for (SfmImage& image : model.images) {
    image.registered = false;
    image.pose = SfmPose{};
    image.point3d.assign(image.points.size(), kInvalidId);
  }
  point_of_track.assign(tracks.size(), kInvalidId);
  init_a = init_b = kInvalidId;
}

double MapperState::max_error(std::uint32_t image) const {
  const SfmCamera& c = model.cameras[model.images[image].camera];
  return scaled_max_error(options.max_error, c.width, c.height);
}

std::size_t MapperState::registered() const {
  std::size_t n = 0;
  for (const SfmImage& image : model.images) n += image.registered;
  return n;
}

void add_observation(MapperState& s, std::uint32_t p, SfmObservation o) {
  s.model.points[p].track.push_back(o);
  s.model.images[o.image].point3d[o.keypoint] = p;
}

void delete_point(MapperState& s, std::uint32_t p) {
  SfmPoint& point = s.model.points[p];
  for (const SfmObservation& o : point.track) {
    s.model.images[o.image].point3d[o.keypoint] = kInvalidId;
  }
  if (!point.track.empty()) {
    const SfmObservation& o = point.track.front();
    const std::uint32_t t = s.track_of[o.image][o.keypoint];
    if (t != kInvalidId) s.point_of_track[t] = kInvalidId;
  }
  point.track.clear();
}

namespace {

TriangulationView view_of(const MapperState& s, const SfmObservation& o) {
  const SfmImage& image = s.model.images[o.image];
  return {&s.model.cameras[image.camera], image.pose, image.points[o.keypoint]};
}

bool reprojects(const MapperState& s, const SfmObservation& o, const Eigen::Vector3d& x) {
  const SfmImage& image = s.model.images[o.image];
  const Eigen::Vector3d c = image.pose.to_camera(x);
  if (!(c.z() > 0)) return false;
  const double e =
      (camera_project(s.model.cameras[image.camera], c) - image.points[o.keypoint]).norm();
  return e <= s.max_error(o.image);
}

// Triangulates one track from its registered observations: all of them first, else the best
// pair (most other views agreeing) plus the views that agree with it.
bool triangulate_track(MapperState& s, std::uint32_t t, const TriangulationOptions& topt) {
  std::vector<SfmObservation> obs;
  for (const SfmObservation& o : s.tracks[t]) {
    if (s.model.images[o.image].registered) obs.push_back(o);
  }
  if (obs.size() < 2) return false;
  std::vector<TriangulationView> views;
  for (const SfmObservation& o : obs) views.push_back(view_of(s, o));
  TriangulatedPoint best = triangulate_point(views, topt);
  std::vector<SfmObservation> kept = obs;
  if (best.status != TriangulationStatus::Ok && obs.size() > 2) {
    std::size_t best_count = 1;
    for (std::size_t i = 0; i < obs.size() && i < 8; ++i) {
      for (std::size_t j = i + 1; j < obs.size() && j < 8; ++j) {
        const std::array<TriangulationView, 2> pair{views[i], views[j]};
        const TriangulatedPoint p = triangulate_point(pair, topt);
        if (p.status != TriangulationStatus::Ok) continue;
        std::vector<SfmObservation> agree;
        for (const SfmObservation& o : obs) {
          if (reprojects(s, o, p.position)) agree.push_back(o);
        }
        if (agree.size() > best_count) {
          best_count = agree.size();
          best = p;
          kept = agree;
        }
      }
    }
    if (best_count < 2) return false;
  }
  if (best.status != TriangulationStatus::Ok) return false;
  const auto p = static_cast<std::uint32_t>(s.model.points.size());
  s.model.points.push_back({best.position, Rgb8{}, best.mean_error, {}});
  for (const SfmObservation& o : kept) add_observation(s, p, o);
  s.point_of_track[t] = p;
  return true;
}

TriangulationOptions triangulation_options(const MapperState& s, const SfmObservation& o) {
  TriangulationOptions topt;
  topt.min_angle = s.options.min_angle;
  topt.max_error = s.max_error(o.image);
  return topt;
}

}  // namespace

std::size_t triangulate_tracks(MapperState& s, std::uint32_t image) {
  std::vector<std::uint32_t> candidates;
  if (image != kInvalidId) {
    for (std::uint32_t t : s.track_of[image]) {
      if (t != kInvalidId) candidates.push_back(t);
    }
  } else {
    for (std::size_t t = 0; t < s.tracks.size(); ++t) {
      candidates.push_back(static_cast<std::uint32_t>(t));
    }
  }
  std::size_t created = 0;
  for (std::uint32_t t : candidates) {
    const std::uint32_t p = s.point_of_track[t];
    if (p == kInvalidId) {
      if (triangulate_track(s, t, triangulation_options(s, s.tracks[t].front()))) ++created;
      continue;
    }
    // Continue the existing point into registered images that see its track and agree.
    for (const SfmObservation& o : s.tracks[t]) {
      const SfmImage& im = s.model.images[o.image];
      if (im.registered && im.point3d[o.keypoint] == kInvalidId &&
          reprojects(s, o, s.model.points[p].position)) {
        add_observation(s, p, o);
      }
    }
  }
  return created;
}

std::size_t filter_points(MapperState& s, const std::vector<std::uint32_t>& points) {
  std::vector<std::uint32_t> all;
  const std::vector<std::uint32_t>* which = &points;
  if (points.empty()) {
    for (std::size_t p = 0; p < s.model.points.size(); ++p) {
      all.push_back(static_cast<std::uint32_t>(p));
    }
    which = &all;
  }
  std::size_t removed = 0;
  for (std::uint32_t p : *which) {
    SfmPoint& point = s.model.points[p];
    if (point.track.empty()) continue;
    std::vector<SfmObservation> keep;
    for (const SfmObservation& o : point.track) {
      if (reprojects(s, o, point.position)) {
        keep.push_back(o);
      } else {
        s.model.images[o.image].point3d[o.keypoint] = kInvalidId;
        ++removed;
      }
    }
    double angle = 0;
    for (std::size_t i = 0; i < keep.size(); ++i) {
      for (std::size_t j = i + 1; j < keep.size(); ++j) {
        angle = std::max(angle, triangulation_angle(s.model.images[keep[i].image].pose.centre(),
                                                    s.model.images[keep[j].image].pose.centre(),
                                                    point.position));
      }
    }
    const SfmObservation first = point.track.front();
    point.track = keep;
    if (keep.size() < 2 || angle < s.options.min_angle) {
      removed += keep.size();
      delete_point(s, p);
      const std::uint32_t t = s.track_of[first.image][first.keypoint];
      if (t != kInvalidId && s.point_of_track[t] == p) s.point_of_track[t] = kInvalidId;
    }
  }
  return removed;
}

void local_bundle_adjustment(MapperState& s, std::uint32_t image) {
  // The new image and the registered images sharing the most points with it.
  std::map<std::uint32_t, std::size_t> shared;
  std::vector<std::uint32_t> points;
  for (std::uint32_t p : s.model.images[image].point3d) {
    if (p == kInvalidId) continue;
    points.push_back(p);
    for (const SfmObservation& o : s.model.points[p].track) {
      if (o.image != image) ++shared[o.image];
    }
  }
  std::vector<std::pair<std::size_t, std::uint32_t>> ranked;
  for (const auto& [im, n] : shared) ranked.push_back({n, im});
  std::sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) {
    return a.first != b.first ? a.first > b.first : a.second < b.second;
  });
  BundleAdjustmentOptions ba;
  ba.images.push_back(image);
  for (const auto& r : ranked) {
    if (ba.images.size() >= s.options.local_ba_images) break;
    ba.images.push_back(r.second);
  }
  ba.refine_focal = ba.refine_principal_point = ba.refine_distortion = false;
  ba.loss = s.options.loss;
  ba.loss_scale = s.options.loss_scale;
  ba.gauge_first = s.init_a;
  ba.gauge_second = s.init_b;
  ba.max_iterations = 50;
  bundle_adjust(s.model, ba);
  std::sort(points.begin(), points.end());
  filter_points(s, points);
}

void global_bundle_adjustment(MapperState& s) {
  BundleAdjustmentOptions ba;
  const bool intrinsics = s.registered() >= s.options.min_images_for_intrinsics;
  ba.refine_focal = intrinsics && s.options.refine_focal;
  ba.refine_principal_point = intrinsics && s.options.refine_principal_point;
  ba.refine_distortion = intrinsics && s.options.refine_distortion;
  ba.loss = s.options.loss;
  ba.loss_scale = s.options.loss_scale;
  ba.gauge_first = s.init_a;
  ba.gauge_second = s.init_b;
  const std::vector<SfmCamera> before = s.model.cameras;
  bundle_adjust(s.model, ba);
  // Implausible intrinsics (a focal collapsing, distortion exploding): back to the previous ones
  // and a BA with them fixed.
  bool reverted = false;
  for (std::size_t c = 0; c < s.model.cameras.size(); ++c) {
    if (!camera_plausible(s.model.cameras[c])) {
      s.model.cameras[c] = before[c];
      ba.constant_cameras.push_back(static_cast<std::uint32_t>(c));
      reverted = true;
    }
  }
  if (reverted) bundle_adjust(s.model, ba);
  filter_points(s, {});
}

void compact_points(SfmReconstruction& model) {
  std::vector<SfmPoint> kept;
  for (SfmImage& image : model.images) {
    std::fill(image.point3d.begin(), image.point3d.end(), kInvalidId);
  }
  for (SfmPoint& p : model.points) {
    if (p.track.size() < 2) continue;
    const auto id = static_cast<std::uint32_t>(kept.size());
    for (const SfmObservation& o : p.track) model.images[o.image].point3d[o.keypoint] = id;
    kept.push_back(std::move(p));
  }
  model.points = std::move(kept);
}

}  // namespace cloudforge::sfm_detail
