// `cloudforge fuse OUT --depth PATTERN --intrinsics FILE [--colour PATTERN] [--poses FILE]`: a
// sequence of RGB-D frames fused into one mesh through the rgbd.fuse stage (so the files are
// checked as a pipeline's are), at the given poses or tracking the camera.
#include <cmath>
#include <cstdio>
#include <utility>

#include "cli_context.hpp"
#include "cloudforge/core/error.hpp"
#include "generated_pipeline.hpp"
#include "write_flags.hpp"

namespace cloudforge::cli {
namespace {

struct FuseCliOptions {
  std::string output, depth, colour, intrinsics, poses, tracking = "frame_to_frame", trajectory,
                                                        texture = "none";
  double voxel = 0.01, trunc = 0, depth_scale = 0, max_depth = 3.0, photometric = 0;
  bool points = false;
  WriteFlags write;
};

void check_metres(const char* flag, double value, bool zero_allowed, const char* zero = "") {
  if (!std::isfinite(value) || value < 0 || (!zero_allowed && value == 0)) {
    throw UsageError(std::string(flag) + ": must be finite metres " +
                     (zero_allowed ? std::string(">= 0 (0: ") + zero + ")" : "> 0"));
  }
}

}  // namespace

Runner add_fuse_command(CLI::App& app, const GlobalOptions& global) {
  auto o = std::make_shared<FuseCliOptions>();
  CLI::App* sub = app.add_subcommand(
      "fuse",
      "Fuse a sequence of depth (+ colour) frames into one mesh (TSDF), tracking the camera "
      "unless poses are given");
  sub->add_option("output", o->output, "Mesh to write (.ply, .obj, .glb), or cloud with --points")
      ->required();
  sub->add_option("--depth", o->depth,
                  "Depth images, a quoted pattern such as 'frames/*_depth.png' (name order)")
      ->required();
  sub->add_option("--colour,--color", o->colour,
                  "Colour images, a pattern matching as many files (paired in name order)");
  sub->add_option("--intrinsics", o->intrinsics,
                  "Calibration: PCL's intrinsics XML or Open3D's camera intrinsic JSON")
      ->required();
  sub->add_option("--poses", o->poses,
                  "Camera -> world pose per frame, in frame order: .json or 4x4 text blocks "
                  "(default: track the camera from the first frame)");
  sub->add_option("--tracking", o->tracking,
                  "Without --poses: register each frame to the last frame (frame_to_frame) or to "
                  "the model ray-cast at the last pose (frame_to_model)")
      ->check(CLI::IsMember({"frame_to_frame", "frame_to_model"}))
      ->capture_default_str();
  sub->add_option("--photometric-weight", o->photometric,
                  "Weight of the colour term in tracking (needs --colour; 0 = geometry only)");
  sub->add_option("--trajectory-out", o->trajectory,
                  "Write each fused frame's camera -> world pose (4x4 text blocks)");
  // A frame lost by tracking is left out and named in a note (hidden by --quiet); the summary
  // line counts the frames fused.
  sub->add_option("--voxel", o->voxel, "Voxel edge [m]")->capture_default_str();
  sub->add_option("--trunc", o->trunc, "Truncation distance [m]; default 4 voxels");
  sub->add_option("--depth-scale", o->depth_scale,
                  "Metres per depth unit [m]; default: the calibration's, else 0.001 for 16-bit");
  sub->add_option("--max-depth", o->max_depth, "Deeper pixels are ignored [m]; 0 = no limit")
      ->capture_default_str();
  sub->add_flag("--points", o->points, "Write the surface as points (one per voxel crossing)");
  sub->add_option("--texture", o->texture,
                  "Project the colour frames onto the mesh: vertex_colors, or atlas (a UV texture: "
                  "write .obj (+ .mtl, .png) or .glb); none keeps the volume's colours")
      ->check(CLI::IsMember({"none", "vertex_colors", "atlas"}))
      ->capture_default_str();
  add_write_flags(sub, o->write);
  return [o, &global]() {
    check_metres("--voxel", o->voxel, false);
    check_metres("--trunc", o->trunc, true, "4 voxels");
    check_metres("--depth-scale", o->depth_scale, true, "the calibration's");
    check_metres("--max-depth", o->max_depth, true, "no limit");
    if (!std::isfinite(o->photometric) || o->photometric < 0) {
      throw UsageError("--photometric-weight: must be finite and >= 0");
    }
    if (o->photometric > 0 && o->colour.empty()) {
      throw UsageError("--photometric-weight: needs --colour");
    }
    if (o->texture != "none" && (o->colour.empty() || o->points)) {
      throw UsageError(std::string("--texture: ") +
                       (o->points ? "is for a mesh, not --points" : "needs --colour"));
    }
    if (!o->poses.empty() && o->photometric > 0) {
      throw UsageError("--photometric-weight: is for tracking, which --poses replaces");
    }
    const double trunc = o->trunc > 0 ? o->trunc : 4 * o->voxel;
    if (trunc < o->voxel) throw UsageError("--trunc: must be at least --voxel");
    const WriteOptions w = write_options(o->write, o->output, global);
    const nlohmann::json text = nlohmann::json::array({{{"type", "rgbd.fuse"},
                                                        {"depth", o->depth},
                                                        {"colour", o->colour},
                                                        {"intrinsics", o->intrinsics},
                                                        {"poses", o->poses},
                                                        {"tracking", o->tracking},
                                                        {"photometric_weight", o->photometric},
                                                        {"trajectory_out", o->trajectory},
                                                        {"voxel_length", o->voxel},
                                                        {"sdf_trunc", trunc},
                                                        {"depth_scale", o->depth_scale},
                                                        {"max_depth", o->max_depth},
                                                        {"output", o->points ? "points" : "mesh"},
                                                        {"texture", o->texture}},
                                                       auto_writer(o->output, w)});
    std::string said;  // rgbd.fuse's last progress message: how many frames it fused
    const pipeline::RunReport r = run_generated_pipeline(text, "fuse", global, &said);
    const std::string frames = said.substr(0, said.find(','));
    if (!global.quiet) {
      const nlohmann::json& s = r.stages[0].summary;
      if (o->points) {
        std::printf("fuse: %s -> %s: %s, %zu points (%.3f s)\n", o->depth.c_str(),
                    o->output.c_str(), frames.c_str(), s.value("points", std::size_t{0}),
                    r.stages[0].wall_seconds);
      } else {
        std::printf("fuse: %s -> %s: %s, %zu vertices, %zu triangles (%.3f s)\n", o->depth.c_str(),
                    o->output.c_str(), frames.c_str(), s.value("vertices", std::size_t{0}),
                    s.value("triangles", std::size_t{0}), r.stages[0].wall_seconds);
      }
    }
    return 0;
  };
}

}  // namespace cloudforge::cli
