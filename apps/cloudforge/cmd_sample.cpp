// `cloudforge sample DIR`: synthetic range scans of the built-in scene, as PCD and PLY; with
// --photos, photographs of the built-in photo scene with K.txt and the true cameras.
#include <cstdio>
#include <filesystem>

#include "cli_context.hpp"
#include "cloudforge/core/error.hpp"
#include "cloudforge/io/io.hpp"
#include "cloudforge/sfm/camera_evaluation.hpp"
#include "cloudforge/synth/range_scanner.hpp"
#include "write_flags.hpp"

namespace cloudforge::cli {
namespace {

struct SampleOptions {
  std::string directory;
  std::size_t scans = 3;
  RangeScanOptions scan;
  WriteFlags write;  // --force only: the encodings are fixed (compressed PCD, binary PLY)
  bool photos = false;
  PhotoSceneOptions photo;
};

}  // namespace

Runner add_sample_command(CLI::App& app, const GlobalOptions& global) {
  auto o = std::make_shared<SampleOptions>();
  CLI::App* sub = app.add_subcommand(
      "sample", "Write synthetic organized range scans of a built-in scene (PCD + PLY)");
  sub->add_option("directory", o->directory, "Folder to write scan_NN.pcd / scan_NN.ply into")
      ->required();
  sub->add_option("--scans", o->scans, "Number of scans from viewpoints around the scene")
      ->capture_default_str()
      ->check(CLI::Range(1, 360));
  sub->add_option("--width", o->scan.width, "Scan width in pixels")
      ->capture_default_str()
      ->check(CLI::Range(1, 20000));
  sub->add_option("--height", o->scan.height, "Scan height in pixels")
      ->capture_default_str()
      ->check(CLI::Range(1, 20000));
  sub->add_option("--noise", o->scan.noise_sigma, "Range noise sigma in metres")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  sub->add_option("--fov", o->scan.horizontal_fov_deg, "Horizontal field of view in degrees")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 179.0));
  sub->add_option("--seed", o->scan.seed, "Noise seed")->capture_default_str();
  sub->add_flag("--photos", o->photos,
                "Instead: photographs of the built-in photo scene (view_NN.png, --views of them, "
                "640x480), K.txt, and the true cameras in gt_cameras/ (for sfm and sfm-compare)");
  sub->add_option("--views", o->photo.views, "With --photos: photographs on an arc")
      ->capture_default_str()
      ->check(CLI::Range(2, 360));
  add_force_flag(sub, o->write);
  return [o, &global]() {
    if (o->photos) {
      for (const TrueCamera& c : write_photo_scene_folder(o->directory, o->photo)) {
        if (!global.quiet)
          std::printf("%s\n", (std::filesystem::path(o->directory) / c.name).c_str());
      }
      return 0;
    }
    std::error_code ec;
    std::filesystem::create_directories(o->directory, ec);
    if (ec) throw IoError(o->directory, "cannot create the folder: " + ec.message());
    const auto poses = sample_scene_viewpoints(o->scans);
    for (std::size_t i = 0; i < poses.size(); ++i) {
      RangeScanOptions scan = o->scan;
      scan.sensor_to_world = poses[i];
      scan.seed = o->scan.seed + i;
      const PointCloud cloud = scan_sample_scene(scan);
      char stem[32];
      std::snprintf(stem, sizeof(stem), "scan_%02zu", i);
      const std::string base = (std::filesystem::path(o->directory) / stem).string();
      WriteOptions pcd = write_options(o->write, base + ".pcd", global);
      pcd.encoding = Encoding::Compressed;
      write_point_cloud(base + ".pcd", cloud, pcd);
      write_point_cloud(base + ".ply", cloud, write_options(o->write, base + ".ply", global));
      if (!global.quiet) std::printf("%s.pcd\n%s.ply\n", base.c_str(), base.c_str());
    }
    return 0;
  };
}

}  // namespace cloudforge::cli
