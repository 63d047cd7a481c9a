// The output folder of a photographs-to-model run.
#include "cloudforge/sfm/sfm_output.hpp"

#include <filesystem>

#include "cloudforge/core/error.hpp"
#include "cloudforge/sfm/colmap_text.hpp"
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

void write_model(const fs::path& folder, const SfmReconstruction& model) {
  make_folder(folder);
  write_colmap_text(folder.string(), model);
  write_sparse_ply((folder / "points.ply").string(), model);
}

}  // namespace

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
  for (std::size_t m = 0; m < result.models.size(); ++m) {
    if (m == 0) {
      write_model(out, result.models[m]);
    } else {
      make_folder(out / "models");
      write_model(out / "models" / std::to_string(m), result.models[m]);
    }
  }
  AtomicFile report((out / "report.json").string());
  report.write(sfm_report_json(result).dump(2) + "\n");
  report.commit();
}

}  // namespace cloudforge
