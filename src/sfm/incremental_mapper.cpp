#include "cloudforge/sfm/incremental_mapper.hpp"

#include <algorithm>
#include <numeric>
#include <string>

#include "cloudforge/core/error.hpp"
#include "cloudforge/sfm/absolute_pose.hpp"
#include "cloudforge/sfm/camera_models.hpp"
#include "sfm/mapper_state.hpp"

namespace cloudforge {
namespace {

using sfm_detail::MapperState;

void validate(const SfmMapperInput& input, const SfmMapperOptions& o) {
  for (const SfmCamera& c : input.cameras) validate_camera(c);
  for (const SfmImage& image : input.images) {
    if (image.camera >= input.cameras.size()) {
      throw InvalidArgument("images", "image " + image.name + " has camera index " +
                                          std::to_string(image.camera) + " out of range");
    }
  }
  if (!(o.max_error > 0)) throw InvalidArgument("max_error", "must be > 0 pixels");
  if (!(o.min_angle >= 0)) throw InvalidArgument("min_angle", "must be >= 0 degrees");
  if (!(o.init_min_angle >= 0)) throw InvalidArgument("init_min_angle", "must be >= 0 degrees");
  if (!(o.loss_scale > 0)) throw InvalidArgument("loss_scale", "must be > 0 pixels");
  if (o.min_pnp_inliers < 4) throw InvalidArgument("min_pnp_inliers", "must be >= 4");
  if (o.local_ba_images < 1) throw InvalidArgument("local_ba_images", "must be >= 1");
  if (o.global_ba_every < 1) throw InvalidArgument("global_ba_every", "must be >= 1");
}

std::size_t num_points(const SfmReconstruction& model) {
  std::size_t n = 0;
  for (const SfmPoint& p : model.points) n += p.track.size() >= 2;
  return n;
}

// Tries the pair as the initial pair of a fresh model.
bool try_initial_pair(MapperState& s, const SfmVerifiedPair& pair) {
  s.reset();
  s.init_a = pair.image_a;
  s.init_b = pair.image_b;
  s.model.images[pair.image_a].registered = true;
  s.model.images[pair.image_b].registered = true;
  s.model.images[pair.image_b].pose = pair.geometry.relative_pose;
  sfm_detail::triangulate_tracks(s, pair.image_b);
  if (num_points(s.model) < s.options.min_pnp_inliers) return false;
  sfm_detail::global_bundle_adjustment(s);
  return num_points(s.model) >= s.options.min_pnp_inliers;
}

struct Registration {
  bool ok = false;
  std::string reason;
};

Registration try_register(MapperState& s, std::uint32_t image) {
  std::vector<Eigen::Vector2d> pixels;
  std::vector<Eigen::Vector3d> world;
  std::vector<std::uint32_t> keypoints, points;
  const SfmImage& im = s.model.images[image];
  for (std::uint32_t k = 0; k < im.points.size(); ++k) {
    const std::uint32_t t = s.track_of[image][k];
    if (t == kInvalidId || s.point_of_track[t] == kInvalidId) continue;
    const std::uint32_t p = s.point_of_track[t];
    if (s.model.points[p].track.size() < 2) continue;
    pixels.push_back(im.points[k]);
    world.push_back(s.model.points[p].position);
    keypoints.push_back(k);
    points.push_back(p);
  }
  AbsolutePoseOptions po;
  po.max_error = s.options.max_error;
  po.min_num_inliers = s.options.min_pnp_inliers;
  po.min_inlier_ratio = s.options.min_pnp_inlier_ratio;
  po.seed = s.options.seed * 1000003u + image;
  const AbsolutePoseResult r =
      estimate_absolute_pose(s.model.cameras[im.camera], pixels, world, po);
  if (!r.success) {
    return {false, "absolute pose failed: " + std::to_string(r.inliers.size()) + " inliers of " +
                       std::to_string(pixels.size()) + " visible points"};
  }
  SfmImage& reg = s.model.images[image];
  reg.pose = r.pose;
  reg.registered = true;
  for (std::uint32_t i : r.inliers) {
    sfm_detail::add_observation(s, points[i], {image, keypoints[i]});
  }
  return {true, {}};
}

// Registers images one by one until none can be added.
void grow(MapperState& s, const std::vector<char>& used, std::vector<std::string>& reason,
          std::size_t model_index) {
  const std::size_t n = s.model.images.size();
  std::vector<char> failed(n, 0);
  std::size_t since_global = 0;
  while (true) {
    std::vector<std::pair<std::size_t, std::uint32_t>> candidates;
    for (std::uint32_t i = 0; i < n; ++i) {
      if (used[i] || s.model.images[i].registered || failed[i]) continue;
      std::size_t visible = 0;
      for (std::uint32_t t : s.track_of[i]) {
        visible += t != kInvalidId && s.point_of_track[t] != kInvalidId;
      }
      if (visible == 0) continue;
      if (visible < s.options.min_pnp_inliers) {
        reason[i] = "sees " + std::to_string(visible) + " triangulated points (fewer than " +
                    std::to_string(s.options.min_pnp_inliers) + ")";
        continue;
      }
      candidates.push_back({visible, i});
    }
    std::sort(candidates.begin(), candidates.end(), [](const auto& a, const auto& b) {
      return a.first != b.first ? a.first > b.first : a.second < b.second;
    });
    std::uint32_t added = kInvalidId;
    for (const auto& c : candidates) {
      const Registration r = try_register(s, c.second);
      if (r.ok) {
        added = c.second;
        break;
      }
      failed[c.second] = 1;
      reason[c.second] = r.reason;
    }
    if (s.options.cancel != nullptr && s.options.cancel->load()) throw Cancelled();
    if (added == kInvalidId) break;
    std::fill(failed.begin(), failed.end(), 0);
    sfm_detail::triangulate_tracks(s, added);
    sfm_detail::local_bundle_adjustment(s, added);
    if (++since_global >= s.options.global_ba_every) {
      sfm_detail::global_bundle_adjustment(s);
      sfm_detail::triangulate_tracks(s, kInvalidId);
      since_global = 0;
    }
    if (s.options.progress) {
      s.options.progress(
          {model_index, s.registered(), n, "registered " + s.model.images[added].name});
    }
  }
}

}  // namespace

SfmMapperResult reconstruct_incremental(const SfmMapperInput& input,
                                        const SfmMapperOptions& options) {
  validate(input, options);
  SfmMapperResult result;
  MapperState s(input, options, build_tracks(input));
  const std::size_t n = input.images.size();
  std::vector<char> used(n, 0), in_pair(n, 0);
  std::vector<std::string> reason(n, "in no verified image pair");
  for (const SfmVerifiedPair& p : input.pairs) {
    if (p.matches.empty()) continue;
    in_pair[p.image_a] = in_pair[p.image_b] = 1;
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (in_pair[i]) reason[i] = "no initial pair and no overlap with a reconstructed model";
  }
  // Initial pair candidates: most inliers first.
  std::vector<std::size_t> order(input.pairs.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return input.pairs[a].matches.size() > input.pairs[b].matches.size();
  });
  std::vector<char> tried(input.pairs.size(), 0);
  std::vector<SfmReconstruction> models;
  for (std::size_t m = 0; m < options.max_models; ++m) {
    bool initialized = false;
    for (const double angle : {options.init_min_angle, 0.5 * options.init_min_angle}) {
      std::size_t tries = 0;
      for (std::size_t k = 0; k < order.size() && !initialized && tries < options.init_max_tries;
           ++k) {
        const SfmVerifiedPair& pair = input.pairs[order[k]];
        if (tried[order[k]] || used[pair.image_a] || used[pair.image_b]) continue;
        if (!pair.geometry.has_pose || pair.matches.size() < options.init_min_inliers ||
            pair.geometry.triangulation_angle < angle) {
          continue;
        }
        tried[order[k]] = 1;
        ++tries;
        initialized = try_initial_pair(s, pair);
      }
      if (initialized) {
        if (angle < options.init_min_angle) {
          result.warnings.push_back("model " + std::to_string(models.size()) +
                                    ": initial pair with a small triangulation angle (< " +
                                    std::to_string(options.init_min_angle) + " degrees)");
        }
        break;
      }
    }
    if (!initialized) {
      if (models.empty()) {
        std::size_t candidates = 0;
        for (const SfmVerifiedPair& pair : input.pairs) {
          candidates += pair.geometry.has_pose && pair.matches.size() >= options.init_min_inliers;
        }
        result.warnings.push_back("no initial pair: " + std::to_string(candidates) + " of " +
                                  std::to_string(input.pairs.size()) +
                                  " pairs have a relative pose and at least " +
                                  std::to_string(options.init_min_inliers) +
                                  " matches, and none of those triangulated enough points");
      }
      break;
    }
    grow(s, used, reason, models.size());
    for (int round = 0; round < 2; ++round) {
      sfm_detail::global_bundle_adjustment(s);
      sfm_detail::triangulate_tracks(s, kInvalidId);
    }
    sfm_detail::global_bundle_adjustment(s);
    sfm_detail::compact_points(s.model);
    for (std::size_t i = 0; i < n; ++i) used[i] = used[i] || s.model.images[i].registered;
    const std::size_t registered = s.registered();
    if (registered < std::max<std::size_t>(2, options.min_model_images)) {
      result.warnings.push_back("a model of " + std::to_string(registered) +
                                " images was dropped (fewer than min_model_images)");
      for (std::size_t i = 0; i < n; ++i) {
        if (s.model.images[i].registered) reason[i] = "its model was too small";
      }
      continue;
    }
    models.push_back(s.model);
  }
  std::vector<std::size_t> by_size(models.size());
  std::iota(by_size.begin(), by_size.end(), std::size_t{0});
  std::vector<SfmModelStats> stats;
  for (const SfmReconstruction& model : models) stats.push_back(model_stats(model));
  std::stable_sort(by_size.begin(), by_size.end(), [&](std::size_t a, std::size_t b) {
    return stats[a].registered_images > stats[b].registered_images;
  });
  std::vector<char> in_model(n, 0);
  for (std::size_t k : by_size) {
    result.models.push_back(std::move(models[k]));
    result.stats.push_back(stats[k]);
    for (std::size_t i = 0; i < n; ++i)
      in_model[i] = in_model[i] || result.models.back().images[i].registered;
  }
  for (std::uint32_t i = 0; i < n; ++i) {
    if (!in_model[i]) result.unregistered.push_back({i, reason[i]});
  }
  if (result.models.size() > 1) {
    result.warnings.push_back("the view graph gave " + std::to_string(result.models.size()) +
                              " separate models");
  }
  return result;
}

}  // namespace cloudforge
