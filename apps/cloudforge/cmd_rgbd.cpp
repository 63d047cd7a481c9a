// `cloudforge rgbd DEPTH OUT --intrinsics FILE [--colour IMAGE]`: one depth (+ colour) frame to an
// organized coloured cloud, through the readers.rgbd stage (so the files are checked as a
// pipeline's are: the output may not replace an input).
#include <cmath>
#include <cstdio>
#include <utility>

#include "cli_context.hpp"
#include "cloudforge/core/error.hpp"
#include "generated_pipeline.hpp"
#include "write_flags.hpp"

namespace cloudforge::cli {
namespace {

struct RgbdCliOptions {
  std::string depth, output, colour, intrinsics;
  double depth_scale = 0, max_depth = 0;
  WriteFlags write;
};

}  // namespace

Runner add_rgbd_command(CLI::App& app, const GlobalOptions& global) {
  auto o = std::make_shared<RgbdCliOptions>();
  CLI::App* sub = app.add_subcommand(
      "rgbd", "A depth image (+ colour) and its intrinsics to an organized coloured cloud");
  sub->add_option("depth", o->depth, "Depth image: 16-bit PNG/TIFF/PGM or float TIFF")->required();
  sub->add_option("output", o->output, "Cloud to write (.pcd keeps the organized layout)")
      ->required();
  sub->add_option("--intrinsics", o->intrinsics,
                  "Calibration: PCL's intrinsics XML or Open3D's camera intrinsic JSON")
      ->required();
  sub->add_option("--colour,--color", o->colour, "Colour image (PNG, JPEG, TIFF)");
  sub->add_option("--depth-scale", o->depth_scale,
                  "Metres per depth unit [m]; default: the calibration's, else 0.001 for 16-bit");
  sub->add_option("--max-depth", o->max_depth, "Deeper pixels are invalid [m]; 0 = no limit");
  add_write_flags(sub, o->write);
  return [o, &global]() {
    for (const auto& [flag, value] :
         {std::pair{"--depth-scale", o->depth_scale}, std::pair{"--max-depth", o->max_depth}}) {
      if (!(value >= 0) || !std::isfinite(value)) {
        throw UsageError(std::string(flag) + ": must be finite metres >= 0 (0: the default)");
      }
    }
    const WriteOptions w = write_options(o->write, o->output, global);
    const nlohmann::json text = nlohmann::json::array({{{"type", "readers.rgbd"},
                                                        {"filename", o->depth},
                                                        {"colour", o->colour},
                                                        {"intrinsics", o->intrinsics},
                                                        {"depth_scale", o->depth_scale},
                                                        {"max_depth", o->max_depth}},
                                                       auto_writer(o->output, w)});
    const pipeline::RunReport r = run_generated_pipeline(text, "rgbd", global);
    if (!global.quiet) {
      const nlohmann::json& s = r.stages[0].summary;
      std::printf("rgbd: %s -> %s: %zu points (%.3f s)\n", o->depth.c_str(), o->output.c_str(),
                  s.value("points", std::size_t{0}), r.stages[0].wall_seconds);
    }
    return 0;
  };
}

}  // namespace cloudforge::cli
