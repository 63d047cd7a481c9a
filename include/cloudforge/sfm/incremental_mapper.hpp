#pragma once
// Incremental structure from motion (COLMAP's mapper, Schoenberger & Frahm 2016): tracks from the
// verified matches, an initial pair, then image after image registered by PnP, new points
// triangulated, local and global bundle adjustment, re-triangulation and outlier filtering. Each
// connected component of the view graph becomes its own model.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "cloudforge/sfm/bundle_adjustment.hpp"
#include "cloudforge/sfm/reconstruction.hpp"
#include "cloudforge/sfm/two_view.hpp"

namespace cloudforge {

// A verified image pair: the inlier matches (keypoint indices of image_a, image_b; usually
// geometry.inliers) and its two-view geometry (relative pose and configuration).
struct SfmVerifiedPair {
  std::uint32_t image_a = 0, image_b = 0;
  std::vector<KeypointMatch> matches;
  TwoViewGeometry geometry;
};

struct SfmMapperInput {
  std::vector<SfmCamera> cameras;  // first guesses of the intrinsics
  // name, camera (index into cameras) and points (keypoints, pixels) are read; poses ignored.
  std::vector<SfmImage> images;
  std::vector<SfmVerifiedPair> pairs;
};

struct SfmMapperProgress {
  std::size_t model = 0;       // index of the model being built
  std::size_t registered = 0;  // images registered in it so far
  std::size_t total = 0;       // images in the input
  std::string_view message;
};

struct SfmMapperOptions {
  std::size_t init_min_inliers = 50;  // matches, the initial pair has at least this many
  double init_min_angle = 8;          // degrees, median triangulation angle of the initial pair
  std::size_t init_max_tries = 20;    // initial pairs tried per model before giving up
  std::size_t min_pnp_inliers = 25;   // 2D-3D inliers to register an image
  double min_pnp_inlier_ratio = 0.2;  // inliers / visible triangulated points at least this
  double max_error = 4;    // pixels at a 3072-pixel side (scaled), error of a kept observation
  double min_angle = 1.5;  // degrees, triangulation angle of a kept point
  std::size_t local_ba_images = 6;      // images refined in the local BA (new + best connected)
  std::size_t global_ba_every = 5;      // a global BA after this many new images (and at end)
  SfmLoss loss = SfmLoss::Cauchy;       // robust loss of every bundle adjustment
  double loss_scale = 1;                // pixels, where that loss departs from least squares
  bool refine_focal = true;             // refine focal lengths in global BA
  bool refine_principal_point = false;  // refine principal points in global BA
  bool refine_distortion = true;        // refine distortion in global BA
  std::size_t min_images_for_intrinsics = 3;  // registered images before intrinsics are refined
  std::size_t min_model_images = 2;           // smaller models are dropped (with a warning)
  std::size_t max_models = 50;                // models built at most
  std::uint64_t seed = 0;                     // seeds every RANSAC
  std::function<void(const SfmMapperProgress&)> progress;  // optional
  const std::atomic<bool>* cancel = nullptr;  // optional; when raised, throws Cancelled
};

struct SfmModelStats {
  std::size_t registered_images = 0;
  std::size_t points = 0;
  std::size_t observations = 0;
  double mean_reprojection_error = 0;  // pixels, over every observation
  double mean_track_length = 0;        // observations per point
};

struct SfmUnregisteredImage {
  std::uint32_t image = 0;  // index into the input's images
  std::string reason;
};

struct SfmMapperResult {
  // One model per reconstructed component, most registered images first. Each holds every input
  // image (same indices as the input; registered false when not in this model) and every camera.
  std::vector<SfmReconstruction> models;
  std::vector<SfmModelStats> stats;                // per model
  std::vector<SfmUnregisteredImage> unregistered;  // images in no model, with the reason
  std::vector<std::string> warnings;
};

// Tracks: connected components of keypoints linked by the pairs' matches (union-find; pairs with
// more matches first), where a union that would put two keypoints of one image into one track is
// refused (one of the matches is wrong). Sorted by their smallest (image, keypoint); observations
// sorted by (image, keypoint); single keypoints are no track.
std::vector<std::vector<SfmObservation>> build_tracks(const SfmMapperInput& input);

// Runs the mapper. Deterministic for a seed whatever the thread count (its RANSACs and Ceres run
// on one thread; see BundleAdjustmentOptions::num_threads). InvalidArgument for an
// image whose camera index, or a pair whose image or keypoint index, is out of range.
SfmMapperResult reconstruct_incremental(const SfmMapperInput& input,
                                        const SfmMapperOptions& options = {});

// Counts and mean errors of a model.
SfmModelStats model_stats(const SfmReconstruction& model);

}  // namespace cloudforge
