// The output folder of a photographs-to-model run.
#include "cloudforge/sfm/sfm_output.hpp"

#include <filesystem>

#include "cloudforge/core/error.hpp"
#include "cloudforge/io/io.hpp"
#include "cloudforge/sfm/camera_models.hpp"
#include "cloudforge/sfm/colmap_text.hpp"
#include "cloudforge/sfm/model_merge.hpp"
#include "io/atomic_file.hpp"

namespace cloudforge {
namespace {

namespace fs = std::filesystem;
using io::detail::AtomicFile;
using nlohmann::json;

void make_folder(const fs::path& folder) {
  std::error_code ec;
  if (fs::is_directory(folder, ec)) return;
  if (!fs::create_directory(folder, ec) && !fs::is_directory(folder)) {
    throw IoError(folder.string(), "cannot create the folder: " + ec.message());
  }
}

constexpr const char* kModelFiles[] = {"cameras.txt", "images.txt", "points3D.txt", "points.ply",
                                       "cameras.ply"};

// Our own files from an earlier run (never anything else): a failed or smaller run must not
// leave an old model beside the new report. Links among them are removed, not followed.
void remove_earlier_outputs(const fs::path& out) {
  std::error_code ec;
  for (const char* name : kModelFiles) fs::remove(out / name, ec);
  fs::remove(out / "report.json", ec);
  const fs::path models = out / "models";
  if (fs::is_symlink(models, ec) || !fs::is_directory(models, ec)) return;
  for (const auto& entry : fs::directory_iterator(models, ec)) {
    const std::string n = entry.path().filename().string();
    if (n.empty() || n.find_first_not_of("0123456789") != std::string::npos ||
        fs::is_symlink(entry.path(), ec)) {
      continue;
    }
    for (const char* name : kModelFiles) fs::remove(entry.path() / name, ec);
    fs::remove(entry.path(), ec);  // only when now empty
  }
  fs::remove(models, ec);  // only when now empty
}

void write_model(const fs::path& folder, const SfmReconstruction& model) {
  make_folder(folder);
  write_colmap_text(folder.string(), model);
  write_sparse_ply((folder / "points.ply").string(), model);
  write_mesh((folder / "cameras.ply").string(), camera_frustums(model));
}

}  // namespace

TriangleMesh camera_frustums(const SfmReconstruction& model, double depth) {
  if (!(depth > 0)) depth = 0.1 * median_viewing_distance(model);
  std::size_t registered = 0, k = 0;
  for (const SfmImage& image : model.images) registered += image.registered;
  TriangleMesh mesh;
  for (const SfmImage& image : model.images) {
    if (!image.registered) continue;
    const SfmCamera& camera = model.cameras[image.camera];
    const double w = camera.width, h = camera.height;
    const auto base = static_cast<std::uint32_t>(mesh.vertices.size());
    mesh.vertices.push_back(image.pose.centre().cast<float>());
    for (const Eigen::Vector2d& corner : {Eigen::Vector2d(0, 0), Eigen::Vector2d(w, 0),
                                          Eigen::Vector2d(w, h), Eigen::Vector2d(0, h)}) {
      const Eigen::Vector2d ray = camera_pixel_to_normalized(camera, corner);
      const Eigen::Vector3d in_camera = depth * Eigen::Vector3d(ray.x(), ray.y(), 1);
      mesh.vertices.push_back(
          (image.pose.rotation.conjugate() * (in_camera - image.pose.translation)).cast<float>());
    }
    for (std::uint32_t s = 0; s < 4; ++s)
      mesh.triangles.push_back({base, base + 1 + s, base + 1 + (s + 1) % 4});
    mesh.triangles.push_back({base + 1, base + 3, base + 2});  // the image plane, two triangles
    mesh.triangles.push_back({base + 1, base + 4, base + 3});
    const double t =
        registered > 1 ? static_cast<double>(k) / static_cast<double>(registered - 1) : 0;
    const Rgb8 colour{static_cast<std::uint8_t>(255 * (1 - t)), 64,
                      static_cast<std::uint8_t>(255 * t)};
    for (int v = 0; v < 5; ++v) mesh.vertex_colors.push_back(colour);
    ++k;
  }
  return mesh;
}

json sfm_report_json(const SfmRunResult& r) {
  json images = json::array();
  for (std::size_t i = 0; i < r.image_set.images.size(); ++i) {
    const ImageSetEntry& e = r.image_set.images[i];
    images.push_back(
        {{"name", e.name},
         {"camera", e.camera},
         {"focal_source",
          std::string(name_of(std::span<const NamedValue<FocalSource>>(kFocalSourceNames),
                              e.focal_source))},
         {"features", i < r.features.size() ? r.features[i] : std::size_t{0}}});
  }
  json models = json::array();
  for (const SfmModelStats& s : r.stats) {
    models.push_back({{"registered_images", s.registered_images},
                      {"points", s.points},
                      {"observations", s.observations},
                      {"mean_reprojection_error", s.mean_reprojection_error},
                      {"mean_track_length", s.mean_track_length}});
  }
  json unregistered = json::array();
  for (const auto& u : r.unregistered) {
    unregistered.push_back({{"image", r.image_set.images.at(u.image).name}, {"reason", u.reason}});
  }
  const SfmStepSeconds& t = r.seconds;
  return {{"images", images},
          {"pairs_matched", r.pairs_matched},
          {"pairs_verified", r.pairs_verified},
          {"parallel_images", r.parallel_images},
          {"models", models},
          {"unregistered", unregistered},
          {"notes", r.notes},
          {"groups", r.groups},
          {"group_registered", r.group_registered},
          {"seconds",
           {{"features", t.features},
            {"matching", t.matching},
            {"verification", t.verification},
            {"mapping", t.mapping},
            {"coloring", t.coloring},
            {"merging", t.merging},
            {"total", t.total}}}};
}

void write_sfm_outputs(const std::string& folder, const SfmRunResult& result) {
  const fs::path out(folder);
  make_folder(out);
  remove_earlier_outputs(out);
  for (std::size_t m = 0; m < result.models.size(); ++m) {
    if (m == 0) {
      write_model(out, result.models[m]);
    } else {
      make_folder(out / "models");
      write_model(out / "models" / std::to_string(m), result.models[m]);
    }
  }
  AtomicFile report((out / "report.json").string());
  report.write(sfm_report_json(result).dump(2, ' ', false, json::error_handler_t::replace) + "\n");
  report.commit();
}

}  // namespace cloudforge
