// `cloudforge sfm IMAGES OUT`: photographs to a sparse model (COLMAP's text model, the coloured
// points as PLY, a JSON report), and `cloudforge sfm-compare MODEL TRUTH`: a model's cameras
// against the true ones (Strecha's .camera files or another COLMAP text model).
#include <cstdio>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "cli_context.hpp"
#include "cloudforge/sfm/camera_evaluation.hpp"
#include "cloudforge/sfm/colmap_text.hpp"
#include "cloudforge/sfm/sfm_output.hpp"

namespace cloudforge::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct SfmCliOptions {
  std::string images, output, k_file, camera_model = "SIMPLE_RADIAL", loss = "cauchy";
  std::uint32_t max_image_size = 3200;
  std::size_t max_features = 8192;
  std::size_t group_size = 0;
  double group_overlap = 0.25;
  bool single_camera = false, refine_k = false;
  std::uint64_t seed = 0;
};

int run_sfm(const SfmCliOptions& o, const GlobalOptions& global) {
  std::error_code ec;
  if (!fs::is_directory(o.images, ec)) throw UsageError(o.images + ": is not a folder of images");
  const fs::path out(o.output);
  if (fs::exists(out, ec) && !fs::is_directory(out, ec)) {
    throw UsageError(o.output + ": exists and is not a folder");
  }
  if (!fs::exists(out, ec) && !fs::is_directory(out.has_parent_path() ? out.parent_path() : ".")) {
    throw UsageError(o.output + ": its parent folder does not exist");
  }
  SfmOptions options;
  options.images.max_image_size = o.max_image_size;
  options.images.single_camera = o.single_camera;
  options.images.k_file = o.k_file;
  options.images.model =
      *value_named(std::span<const NamedValue<CameraModel>>(kCameraModelNames), o.camera_model);
  options.sift.max_num_features = o.max_features;
  options.verification.seed = o.seed;
  options.mapper.seed = o.seed;
  options.mapper.loss = *value_named(std::span<const NamedValue<SfmLoss>>(kSfmLossNames), o.loss);
  options.refine_given_intrinsics = o.refine_k;
  if (o.group_size > 0 && o.group_size < 3) {
    throw UsageError("--group-size: must be 0 (one reconstruction) or at least 3");
  }
  if (o.group_size > 0) {
    options.grouped = true;
    options.grouping.max_group_images = o.group_size;
    options.grouping.overlap = o.group_overlap;
  }
  SfmRunResult result;
  {
    ProgressBar bar("sfm", global.quiet);
    result = reconstruct_images(o.images, options, bar.progress());
  }
  write_sfm_outputs(o.output, result);
  if (!global.quiet) {
    for (const std::string& note : result.notes) std::fprintf(stderr, "note: %s\n", note.c_str());
    for (const auto& u : result.unregistered) {
      std::fprintf(stderr, "note: %s not registered: %s\n",
                   result.image_set.images[u.image].name.c_str(), u.reason.c_str());
    }
    const std::size_t n = result.image_set.images.size();
    if (result.models.empty()) {
      std::printf("sfm: %s: %zu images, no model (%zu of %zu pairs verified)\n", o.images.c_str(),
                  n, result.pairs_verified, result.pairs_matched);
    }
    for (std::size_t m = 0; m < result.stats.size(); ++m) {
      const SfmModelStats& s = result.stats[m];
      std::printf(
          "sfm: model %zu: %zu of %zu images registered, %zu points, reprojection %.3f px, "
          "track %.2f\n",
          m, s.registered_images, n, s.points, s.mean_reprojection_error, s.mean_track_length);
    }
    for (std::size_t g = 0; g < result.groups.size(); ++g) {
      std::printf("sfm: group %zu: %zu images, %zu registered\n", g, result.groups[g].size(),
                  result.group_registered[g]);
    }
    const SfmStepSeconds& t = result.seconds;
    std::printf(
        "sfm: %.2f s (features %.2f, matching %.2f, verification %.2f, mapping %.2f) -> %s\n",
        t.total, t.features, t.matching, t.verification, t.mapping, o.output.c_str());
  }
  return result.models.empty() ? 1 : 0;
}

std::vector<TrueCamera> read_truth(const std::string& path) {
  std::error_code ec;
  if (fs::exists(fs::path(path) / "images.txt", ec)) {
    return cameras_of(read_colmap_text(path).reconstruction);
  }
  return read_strecha_cameras(path);
}

int run_compare(const std::string& model_path, const std::string& truth_path, bool as_json) {
  const SfmReconstruction model = read_colmap_text(model_path).reconstruction;
  const std::vector<TrueCamera> truth = read_truth(truth_path);
  const CameraComparison c = compare_cameras(model, truth);
  const SfmModelStats stats = model_stats(model);
  if (as_json) {
    json cameras = json::array();
    for (const CameraError& e : c.cameras) {
      cameras.push_back({{"name", e.name},
                         {"registered", e.registered},
                         {"centre_error", e.centre_error},
                         {"rotation_error_deg", e.rotation_error_deg}});
    }
    const json j = {{"images", truth.size()},
                    {"registered", c.registered},
                    {"median_centre_error", c.median_centre_error},
                    {"max_centre_error", c.max_centre_error},
                    {"median_rotation_error_deg", c.median_rotation_error_deg},
                    {"max_rotation_error_deg", c.max_rotation_error_deg},
                    {"scene_extent", c.scene_extent},
                    {"scale", c.alignment.scale},
                    {"mean_reprojection_error", stats.mean_reprojection_error},
                    {"points", stats.points},
                    {"cameras", cameras}};
    std::printf("%s\n", j.dump(2, ' ', false, json::error_handler_t::replace).c_str());
    return 0;
  }
  std::printf(
      "cameras: %zu of %zu registered (aligned by the least-squares similarity, scale %.6g)\n",
      c.registered, truth.size(), c.alignment.scale);
  for (const CameraError& e : c.cameras) {
    if (e.registered) {
      std::printf("  %-24s centre %.6g  rotation %.4f deg\n", e.name.c_str(), e.centre_error,
                  e.rotation_error_deg);
    } else {
      std::printf("  %-24s not registered\n", e.name.c_str());
    }
  }
  std::printf("centre error: median %.6g, max %.6g (scene extent %.6g)\n", c.median_centre_error,
              c.max_centre_error, c.scene_extent);
  std::printf("rotation error: median %.4f deg, max %.4f deg\n", c.median_rotation_error_deg,
              c.max_rotation_error_deg);
  std::printf("model: %zu points, mean reprojection error %.3f px\n", stats.points,
              stats.mean_reprojection_error);
  return 0;
}

}  // namespace

Runner add_sfm_command(CLI::App& app, const GlobalOptions& global) {
  auto o = std::make_shared<SfmCliOptions>();
  CLI::App* sub = app.add_subcommand(
      "sfm",
      "Photographs to a sparse model: SIFT, matching, geometric verification, incremental "
      "structure from motion with bundle adjustment; writes COLMAP's text model");
  sub->add_option("images", o->images, "Folder of JPEG, PNG or TIFF photographs (and K.txt)")
      ->required();
  sub->add_option("output", o->output,
                  "Folder to write: cameras.txt, images.txt, points3D.txt, points.ply and "
                  "report.json (the largest model; others under models/N)")
      ->required();
  sub->add_option("--max-image-size", o->max_image_size,
                  "Longest image side used [px] (larger images are downscaled; 0 = full size)")
      ->capture_default_str();
  sub->add_option("--max-features", o->max_features, "SIFT keypoints per image at most")
      ->check(CLI::Range(std::size_t{1}, std::size_t{1} << 20))
      ->capture_default_str();
  sub->add_option("--camera-model", o->camera_model,
                  "Camera model of images without K.txt (COLMAP's names)")
      ->check(CLI::IsMember({"SIMPLE_PINHOLE", "PINHOLE", "SIMPLE_RADIAL", "RADIAL", "OPENCV"}))
      ->capture_default_str();
  sub->add_option("--ba-loss", o->loss,
                  "Robust loss of the bundle adjustments (trivial = least squares; 1 px scale)")
      ->check(CLI::IsMember({"cauchy", "huber", "trivial"}))
      ->capture_default_str();
  sub->add_flag("--refine-k", o->refine_k,
                "Refine intrinsics given by K.txt too (default: a given calibration is kept)");
  sub->add_flag("--single-camera", o->single_camera, "One camera (intrinsics) for every image");
  sub->add_option(
      "--k-file", o->k_file,
      "Intrinsics K.txt (3x3); default IMAGES/K.txt when it exists, 'none' to ignore it");
  sub->add_option("--group-size", o->group_size,
                  "Reconstruct in overlapping groups of at most this many images (the view graph "
                  "cut by METIS), merged by similarities, then one bundle adjustment (0 = one "
                  "reconstruction)")
      ->check(CLI::Range(std::size_t{0}, std::size_t{1} << 20));
  sub->add_option("--group-overlap", o->group_overlap,
                  "Fraction of a group's images added from its neighbours (at least 3)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  sub->add_option("--seed", o->seed, "Seed of every RANSAC")->capture_default_str();
  return [o, &global]() { return run_sfm(*o, global); };
}

Runner add_sfm_compare_command(CLI::App& app, const GlobalOptions&) {
  CLI::App* compare = app.add_subcommand(
      "sfm-compare",
      "A sparse model's cameras against the true ones after a similarity alignment: centre and "
      "rotation error per image");
  auto model = std::make_shared<std::string>();
  auto truth = std::make_shared<std::string>();
  auto as_json = std::make_shared<bool>(false);
  compare->add_option("model", *model, "COLMAP text model folder (cameras/images/points3D.txt)")
      ->required();
  compare
      ->add_option("truth", *truth,
                   "The true cameras: a folder of Strecha .camera files, or a COLMAP text model")
      ->required();
  compare->add_flag("--json", *as_json, "Print JSON");
  return [model, truth, as_json]() { return run_compare(*model, *truth, *as_json); };
}

}  // namespace cloudforge::cli
