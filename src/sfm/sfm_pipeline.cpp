// The photographs-to-model chain: each step parallel over images or pairs, results kept in input
// order so that the output does not depend on the thread count.
#include "cloudforge/sfm/sfm_pipeline.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <mutex>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/sfm/bundle_adjustment.hpp"
#include "cloudforge/sfm/camera_models.hpp"
#include "sfm/track_completion.hpp"

namespace cloudforge {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

constexpr std::uint64_t kDefaultMemoryBudget = std::uint64_t{4} << 30;

// Images whose SIFT pyramids fit the budget together (at least one).
// Images whose SIFT pyramids fit the budget together (at least one); an image that alone does
// not fit is refused before anything is extracted (a 12000 x 12000 photograph needs 35 GB).
std::size_t images_at_once(const ImageSet& set, std::uint64_t budget) {
  if (budget == 0) budget = kDefaultMemoryBudget;
  std::size_t largest = 1;
  for (const auto& e : set.images) {
    const std::size_t bytes = sift_peak_bytes(e.scaled_width, e.scaled_height);
    if (bytes > budget) {
      throw IoError(e.path, std::to_string(e.scaled_width) + " x " +
                                std::to_string(e.scaled_height) + " pixels need about " +
                                std::to_string(bytes >> 20) + " MiB for SIFT, more than the " +
                                std::to_string(budget >> 20) +
                                " MiB memory budget: downscale it (max_image_size)");
    }
    largest = std::max(largest, bytes);
  }
  const std::uint64_t fit = budget / largest;
  return std::clamp<std::size_t>(static_cast<std::size_t>(fit), 1, thread_limit());
}

std::vector<SiftFeatures> extract_features(const ImageSet& set, const SfmOptions& options,
                                           std::size_t at_once, const Progress& progress) {
  const std::size_t n = set.images.size();
  std::vector<SiftFeatures> features(n);
  set_sift_threads(1);  // we run images in parallel; OpenCV's own pool would oversubscribe
  std::size_t done = 0;
  std::mutex report;
  for (std::size_t wave = 0; wave < n; wave += at_once) {
    const std::size_t end = std::min(n, wave + at_once);
    parallel_for(end - wave, 1, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = wave + b; i < wave + e; ++i) {
        progress.check_cancelled();
        features[i] = extract_sift(load_sfm_image(set, i), options.sift);
        const std::lock_guard lock(report);
        progress.update(static_cast<double>(++done) / static_cast<double>(n),
                        "features: " + set.images[i].name);
      }
    });
  }
  set_sift_threads(0);
  return features;
}

std::vector<Eigen::Vector2d> keypoint_positions(const SiftFeatures& f) {
  std::vector<Eigen::Vector2d> points;
  points.reserve(f.size());
  for (const auto& k : f.keypoints) points.emplace_back(k.x, k.y);
  return points;
}

// Mean colour of every point over the pixels that observe it, image by image in index order.
void color_points(const ImageSet& set, std::vector<SfmReconstruction>& models,
                  const Progress& progress) {
  const std::size_t n = set.images.size();
  struct Sample {
    std::size_t model;
    std::uint32_t point;
    std::array<std::uint8_t, 3> rgb;
  };
  std::vector<std::vector<Sample>> samples(n);
  parallel_for(n, 1, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      bool seen = false;
      for (const auto& m : models) seen = seen || m.images[i].registered;
      if (!seen) continue;
      progress.check_cancelled();
      const Image rgb = load_sfm_image(set, i, SfmImageColor::Rgb);
      for (std::size_t mi = 0; mi < models.size(); ++mi) {
        const SfmImage& image = models[mi].images[i];
        if (!image.registered) continue;
        for (std::size_t k = 0; k < image.point3d.size(); ++k) {
          if (image.point3d[k] == kInvalidId) continue;
          // COLMAP's pixel centres are at +0.5: the pixel containing the keypoint.
          const auto x = static_cast<std::uint32_t>(
              std::clamp(image.points[k].x(), 0.0, static_cast<double>(rgb.width) - 1));
          const auto y = static_cast<std::uint32_t>(
              std::clamp(image.points[k].y(), 0.0, static_cast<double>(rgb.height) - 1));
          samples[i].push_back({mi,
                                image.point3d[k],
                                {rgb.at<std::uint8_t>(x, y, 0), rgb.at<std::uint8_t>(x, y, 1),
                                 rgb.at<std::uint8_t>(x, y, 2)}});
        }
      }
    }
  });
  std::vector<std::vector<std::array<double, 4>>> sums(models.size());
  for (std::size_t mi = 0; mi < models.size(); ++mi) sums[mi].assign(models[mi].points.size(), {});
  for (const auto& per_image : samples) {
    for (const Sample& s : per_image) {
      auto& sum = sums[s.model][s.point];
      for (int c = 0; c < 3; ++c) sum[c] += s.rgb[c];
      sum[3] += 1;
    }
  }
  for (std::size_t mi = 0; mi < models.size(); ++mi) {
    for (std::size_t p = 0; p < models[mi].points.size(); ++p) {
      const auto& sum = sums[mi][p];
      if (sum[3] == 0) continue;
      auto channel = [&](int c) {
        return static_cast<std::uint8_t>(std::clamp(sum[c] / sum[3] + 0.5, 0.0, 255.0));
      };
      models[mi].points[p].color = {channel(0), channel(1), channel(2)};
    }
  }
}

// Each group mapped alone (its pairs only), the groups' largest models merged by similarities,
// then one global bundle adjustment over everything.
SfmMapperResult map_in_groups(const SfmMapperInput& input, const SfmOptions& options,
                              const SfmMapperOptions& mapping, SfmRunResult& result) {
  result.groups = group_images(input.images.size(), input.pairs, options.grouping);
  const std::size_t g = result.groups.size();
  std::vector<SfmMapperResult> parts(g);
  parallel_for(g, 1, [&](std::size_t b, std::size_t e) {
    for (std::size_t k = b; k < e; ++k) {
      const auto& group = result.groups[k];
      if (group.size() < 2) continue;
      SfmMapperInput sub;
      sub.cameras = input.cameras;
      // Every image keeps its index; only the group's carry their keypoints (a copy per group).
      sub.images.resize(input.images.size());
      for (std::size_t i = 0; i < input.images.size(); ++i) {
        sub.images[i].name = input.images[i].name;
        sub.images[i].camera = input.images[i].camera;
        if (std::binary_search(group.begin(), group.end(), static_cast<std::uint32_t>(i))) {
          sub.images[i].points = input.images[i].points;
        }
      }
      for (const SfmVerifiedPair& p : input.pairs) {
        if (std::binary_search(group.begin(), group.end(), p.image_a) &&
            std::binary_search(group.begin(), group.end(), p.image_b)) {
          sub.pairs.push_back(p);
        }
      }
      SfmMapperOptions mapper = mapping;
      mapper.progress = nullptr;  // groups run concurrently
      parts[k] = reconstruct_incremental(sub, mapper);
    }
  });
  std::vector<SfmReconstruction> models;
  SfmMapperResult out;
  for (std::size_t k = 0; k < g; ++k) {
    result.group_registered.push_back(parts[k].stats.empty() ? 0
                                                             : parts[k].stats[0].registered_images);
    if (!parts[k].models.empty()) models.push_back(std::move(parts[k].models[0]));
    for (const auto& w : parts[k].warnings) {
      out.warnings.push_back("group " + std::to_string(k) + ": " + w);
    }
  }
  if (models.empty()) return out;
  std::stable_sort(models.begin(), models.end(), [](const auto& a, const auto& b) {
    return model_stats(a).registered_images > model_stats(b).registered_images;
  });
  const auto merge_start = Clock::now();
  ModelMergeResult merged = merge_models(models, options.merge);
  out.warnings.insert(out.warnings.end(), merged.notes.begin(), merged.notes.end());
  // Matches across group borders join the tracks the groups saw apart, then one BA over all.
  sfm_detail::complete_tracks(merged.model, input.pairs, mapping.max_error);
  BundleAdjustmentOptions ba;
  ba.loss = mapping.loss;
  ba.loss_scale = mapping.loss_scale;
  ba.refine_focal = mapping.refine_focal;
  ba.refine_principal_point = mapping.refine_principal_point;
  ba.refine_distortion = mapping.refine_distortion;
  bundle_adjust(merged.model, ba);
  result.seconds.merging = seconds_since(merge_start);
  out.stats.push_back(model_stats(merged.model));
  out.models.push_back(std::move(merged.model));
  for (std::uint32_t i = 0; i < input.images.size(); ++i) {
    if (!out.models[0].images[i].registered) {
      out.unregistered.push_back(
          {i, "not registered in its group's model, or its group was not merged"});
    }
  }
  return out;
}

// Cameras and keypoints from the downscaled images back to the photographs' own pixels, as
// COLMAP keeps them (pixel centres at +0.5 scale exactly), so that the model fits the originals.
void to_original_pixels(const ImageSet& set, SfmReconstruction& model) {
  std::vector<bool> scaled(model.cameras.size(), false);
  for (std::size_t i = 0; i < set.images.size(); ++i) {
    const ImageSetEntry& e = set.images[i];
    if (e.width == e.scaled_width && e.height == e.scaled_height) continue;
    const double sx = static_cast<double>(e.width) / e.scaled_width;
    const double sy = static_cast<double>(e.height) / e.scaled_height;
    for (Eigen::Vector2d& p : model.images[i].points) p = Eigen::Vector2d(p.x() * sx, p.y() * sy);
    if (!scaled[e.camera]) {
      model.cameras[e.camera] = scale_camera(model.cameras[e.camera], e.width, e.height);
      scaled[e.camera] = true;
    }
  }
  for (SfmPoint& p : model.points) {  // errors in the same pixels
    double sum = 0;
    for (const SfmObservation& o : p.track) {
      const SfmImage& image = model.images[o.image];
      sum += (camera_project(model.cameras[image.camera], image.pose.to_camera(p.position)) -
              image.points[o.keypoint])
                 .norm();
    }
    if (!p.track.empty()) p.error = sum / static_cast<double>(p.track.size());
  }
}

}  // namespace

SfmRunResult reconstruct_images(const std::string& folder, const SfmOptions& options,
                                const Progress& progress) {
  const auto start = Clock::now();
  SfmRunResult result;
  result.image_set = scan_image_folder(folder, options.images);
  result.notes = result.image_set.notes;
  // COLMAP's text model ends a line with the name: blanks or line breaks cannot be written.
  std::erase_if(result.image_set.images, [&](const ImageSetEntry& e) {
    if (e.name.find_first_of(" \t\r\n") == std::string::npos) return false;
    result.notes.push_back(e.name +
                           ": skipped, COLMAP's text model cannot hold a name with blanks");
    return true;
  });
  if (result.image_set.images.empty()) {
    throw IoError(folder, "no photograph left to reconstruct (see the notes)");
  }
  const ImageSet& set = result.image_set;
  const std::size_t n = set.images.size();

  auto step = Clock::now();
  result.parallel_images = images_at_once(set, options.memory_budget);
  const std::vector<SiftFeatures> features =
      extract_features(set, options, result.parallel_images, progress.part(0, 0.45));
  for (const auto& f : features) result.features.push_back(f.size());
  result.seconds.features = seconds_since(step);

  step = Clock::now();
  const std::vector<ImagePair> pairs = select_image_pairs(features, options.pairs);
  std::vector<std::vector<KeypointMatch>> matches(pairs.size());
  const Progress matching = progress.part(0.45, 0.7);
  parallel_for(pairs.size(), 1, [&](std::size_t b, std::size_t e) {
    for (std::size_t p = b; p < e; ++p) {
      progress.check_cancelled();
      matches[p] = match_descriptors(features[pairs[p].a], features[pairs[p].b], options.matching);
    }
  });
  result.pairs_matched = pairs.size();
  result.seconds.matching = seconds_since(step);
  matching.update(1, "matched " + std::to_string(pairs.size()) + " pairs");

  step = Clock::now();
  SfmMapperInput input;
  input.cameras = set.cameras;
  for (std::size_t i = 0; i < n; ++i) {
    SfmImage image;
    image.name = set.images[i].name;
    image.camera = set.images[i].camera;
    image.points = keypoint_positions(features[i]);
    input.images.push_back(std::move(image));
  }
  std::vector<TwoViewGeometry> geometries(pairs.size());
  parallel_for(pairs.size(), 1, [&](std::size_t b, std::size_t e) {
    for (std::size_t p = b; p < e; ++p) {
      if (matches[p].size() < options.min_matches) continue;
      progress.check_cancelled();
      const SfmImage& a = input.images[pairs[p].a];
      const SfmImage& bimg = input.images[pairs[p].b];
      TwoViewOptions verification = options.verification;
      verification.seed = options.verification.seed + p;  // independent, thread-count free
      geometries[p] = verify_two_view(input.cameras[a.camera], a.points, input.cameras[bimg.camera],
                                      bimg.points, matches[p], verification);
    }
  });
  for (std::size_t p = 0; p < pairs.size(); ++p) {
    TwoViewGeometry& g = geometries[p];
    if (g.config == TwoViewConfig::Degenerate ||
        g.inliers.size() < options.verification.min_num_inliers) {
      continue;
    }
    std::vector<KeypointMatch> inliers = std::move(g.inliers);  // the mapper reads them once
    SfmVerifiedPair pair{pairs[p].a, pairs[p].b, std::move(inliers), std::move(g)};
    input.pairs.push_back(std::move(pair));
  }
  result.pairs_verified = input.pairs.size();
  result.seconds.verification = seconds_since(step);
  progress.update(0.75, "verified " + std::to_string(result.pairs_verified) + " pairs");

  step = Clock::now();
  SfmMapperOptions mapper = options.mapper;
  // A given calibration (K.txt) is trusted: refining fx and fy apart lets them drift on weak
  // geometry (cameras on one level arc) while the reprojection error still looks excellent.
  const bool all_given = std::all_of(set.images.begin(), set.images.end(), [](const auto& e) {
    return e.focal_source == FocalSource::KFile;
  });
  if (all_given && !options.refine_given_intrinsics) {
    mapper.refine_focal = mapper.refine_principal_point = mapper.refine_distortion = false;
  }
  const Progress mapping = progress.part(0.75, 0.95);
  if (!mapper.progress && mapping.report) {
    mapper.progress = [&](const SfmMapperProgress& p) {
      mapping.update(static_cast<double>(p.registered) /
                         static_cast<double>(std::max<std::size_t>(p.total, 1)),
                     p.message);
    };
  }
  SfmMapperResult mapped = options.grouped ? map_in_groups(input, options, mapper, result)
                                           : reconstruct_incremental(input, mapper);
  result.models = std::move(mapped.models);
  result.stats = std::move(mapped.stats);
  result.unregistered = std::move(mapped.unregistered);
  result.notes.insert(result.notes.end(), mapped.warnings.begin(), mapped.warnings.end());
  result.seconds.mapping = seconds_since(step);

  step = Clock::now();
  if (options.color_points && !result.models.empty()) {
    color_points(set, result.models, progress.part(0.95, 1));
  }
  result.seconds.coloring = seconds_since(step);
  for (std::size_t m = 0; m < result.models.size(); ++m) {
    to_original_pixels(set, result.models[m]);
    result.stats[m] = model_stats(result.models[m]);
  }
  result.seconds.total = seconds_since(start);
  progress.update(1, "done");
  return result;
}

}  // namespace cloudforge
