#pragma once
// Bundle adjustment on Ceres: poses, 3D points and (optionally) intrinsics of an SfmReconstruction
// refined by minimising robustified reprojection errors (pixels, through camera_models.hpp's
// projection). Global (every registered image) or local (a subset of images; the other images that
// see their points join with constant poses).
#include <cstddef>
#include <cstdint>
#include <vector>

#include "cloudforge/core/named_values.hpp"
#include "cloudforge/sfm/reconstruction.hpp"

namespace cloudforge {

enum class SfmLoss : std::uint8_t { Trivial, Huber, Cauchy };
inline constexpr NamedValue<SfmLoss> kSfmLossNames[] = {
    {SfmLoss::Trivial, "trivial"}, {SfmLoss::Huber, "huber"}, {SfmLoss::Cauchy, "cauchy"}};

struct BundleAdjustmentOptions {
  SfmLoss loss = SfmLoss::Cauchy;       // robust loss on each observation's squared error
  double loss_scale = 1;                // pixels, where the robust loss departs from least squares
  bool refine_focal = true;             // refine focal length(s) of the cameras involved
  bool refine_principal_point = false;  // refine cx, cy
  bool refine_distortion = true;        // refine the distortion coefficients
  // Images whose poses are refined; empty: every registered image. Points seen by at least one
  // of them are refined; other registered images seeing those points join with constant poses.
  std::vector<std::uint32_t> images;
  std::vector<std::uint32_t> constant_images;   // of `images`, held constant anyway
  std::vector<std::uint32_t> constant_cameras;  // camera indices whose intrinsics stay fixed
  // Gauge: when the problem has fewer than two constant poses, image gauge_first's pose is held
  // and gauge_second's translation component of largest magnitude too (scale). kInvalidId: the
  // first two registered images by index.
  std::uint32_t gauge_first = kInvalidId, gauge_second = kInvalidId;
  std::size_t max_iterations = 100;   // Levenberg-Marquardt iterations at most
  double function_tolerance = 1e-6;   // relative cost change that counts as converged
  double gradient_tolerance = 1e-10;  // Ceres' gradient tolerance
  double parameter_tolerance = 1e-8;  // Ceres' relative step tolerance
  // Ceres threads (0: the project's thread limit). Ceres 2.1 sums costs, gradients and Schur
  // complements in thread-scheduling order, so only 1 gives bit-identical results run to run.
  std::size_t num_threads = 1;
};

struct BundleAdjustmentReport {
  double initial_rms = 0;  // pixels, RMS reprojection error over the observations, before
  double final_rms = 0;    // pixels, after
  std::size_t iterations = 0;
  bool converged = false;  // Ceres stopped on a tolerance (not on the iteration cap or a failure)
  std::size_t num_observations = 0, num_images = 0, num_points = 0;  // in the problem
};

// Refines `model` in place. Points' `error` fields are updated (mean reprojection error over
// their tracks). Bit-identical run to run with num_threads 1 (the default); with more threads the
// results agree to rounding only. InvalidArgument for an unregistered or out-of-range image in
// `images`, invalid camera or option.
BundleAdjustmentReport bundle_adjust(SfmReconstruction& model,
                                     const BundleAdjustmentOptions& options = {});

// RMS reprojection error in pixels over every observation of every registered image's points.
double reprojection_rms(const SfmReconstruction& model);

}  // namespace cloudforge
