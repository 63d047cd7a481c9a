// rgbd.fuse: a sequence of depth (+ colour) frames fused into one TSDF mesh, at the poses of a
// pose file or tracking the camera (frame-to-model or frame-to-frame odometry).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "cloudforge/core/error.hpp"
#include "cloudforge/io/file_pattern.hpp"
#include "cloudforge/io/image/image_io.hpp"
#include "cloudforge/io/poses.hpp"
#include "cloudforge/pipeline/registry.hpp"
#include "cloudforge/rgbd/frame_texture.hpp"
#include "cloudforge/rgbd/fusion.hpp"
#include "pipeline/stage_helpers.hpp"

namespace cloudforge::pipeline {
namespace {

enum class FusionOutput { Mesh, Points };
constexpr NamedValue<FusionOutput> kFusionOutputNames[] = {{FusionOutput::Mesh, "mesh"},
                                                           {FusionOutput::Points, "points"}};

struct FusionStageOptions {
  std::string depth;       // a file pattern: frames/*_depth.png
  std::string colour;      // a file pattern; "" = no colour
  std::string intrinsics;  // intrinsics.xml or Open3D's camera JSON
  std::string poses;       // one camera -> world pose per frame; "" = track the camera
  RgbdTracking tracking = RgbdTracking::FrameToFrame;
  double photometric_weight = 0;  // with colour images
  std::string trajectory_out;     // the poses used, as 4x4 text blocks; "" = none
  double voxel_length = 0.01;
  double sdf_trunc = 0.04;
  double depth_scale = 0;  // metres per unit; 0 = the calibration's, else the image type's
  double max_depth = 3.0;  // metres; 0 = no limit
  std::uint32_t allocation_stride = 1;
  double max_memory_gib = 4;
  FusionOutput output = FusionOutput::Mesh;
  FrameTexture texture = FrameTexture::None;  // the frames' colour projected onto the mesh
  std::size_t texture_views = 24;
};

// One pose per frame: by name when every pose names one of the frames' files (as
// trajectory_out writes them), else in order.
std::vector<Eigen::Isometry3d> read_frame_poses(const std::string& file,
                                                const std::vector<std::string>& frames,
                                                const std::string& pattern) {
  const std::vector<ScanPose> all = read_pose_file(file);
  if (all.size() != frames.size()) {
    throw IoError(file, "holds " + std::to_string(all.size()) + " poses for the " +
                            std::to_string(frames.size()) + " frames " + pattern +
                            " matches: one per frame, in name order");
  }
  return *poses_for(all, frames);  // the counts agree, so an order exists
}

// Float vertices resolve a coordinate c to about c / 2^23: beyond a tenth of a voxel, say so.
void warn_far_from_origin(const std::vector<Eigen::Isometry3d>& poses, double reach, double voxel,
                          StageContext& ctx) {
  double farthest = 0;
  for (const Eigen::Isometry3d& p : poses) {
    farthest = std::max(farthest, p.translation().cwiseAbs().maxCoeff() + reach);
  }
  if (farthest / double(1 << 23) > 0.1 * voxel) {
    detail::warn(ctx, "the poses put the model " + std::to_string(std::lround(farthest)) +
                          " m from the origin, where float coordinates step by more than a "
                          "tenth of a voxel: move the poses near the origin first");
  }
}

// Lost frames are left out and said, one warning each with the odometry's reason.
void report_frames(const RgbdFusion& fused, StageContext& ctx) {
  for (std::size_t i = 0; i < fused.frames.size(); ++i) {
    const RgbdFrameReport& f = fused.frames[i];
    if (f.valid_pixels == 0) detail::warn(ctx, f.depth + ": no pixel has a valid depth");
    if (!f.fused) {
      detail::warn(ctx, "frame " + std::to_string(i) + " (" + f.depth +
                            ") lost track and was left out: " + f.reason);
    }
  }
  if (fused.frames.size() > 1 && fused.lost() + 1 == fused.frames.size()) {
    throw Error(
        "tracking lost every frame after the first, so no model is written (give poses, or check "
        "the frame order, the depth scale and max_depth)");
  }
}

Data fuse_frames(const FusionStageOptions& o, StageContext& ctx) {
  const std::vector<RgbdFrameFiles> frames = pair_rgbd_frames(
      match_files(o.depth), o.colour.empty() ? std::vector<std::string>{} : match_files(o.colour));
  const Image first = read_image(frames[0].depth, {.max_pixels = kMaxFramePixels});
  const RgbdCalibration calibration =
      read_rgbd_calibration(o.intrinsics, {.width = first.width, .height = first.height});
  TsdfOptions t{
      .voxel_length = o.voxel_length,
      .sdf_trunc = o.sdf_trunc,
      .max_depth = o.max_depth,
      .allocation_stride = o.allocation_stride,
      .max_memory_bytes = static_cast<std::uint64_t>(o.max_memory_gib * double(1ULL << 30))};
  if (o.depth_scale > 0) t.depth_scale = o.depth_scale;
  const Progress fusing = ctx.progress.part(0, 0.9);
  RgbdFusion fused = [&] {
    if (!o.poses.empty()) {
      std::vector<std::string> depth_files;
      for (const RgbdFrameFiles& f : frames) depth_files.push_back(f.depth);
      const std::vector<Eigen::Isometry3d> poses = read_frame_poses(o.poses, depth_files, o.depth);
      warn_far_from_origin(poses, o.max_depth > 0 ? o.max_depth : 10.0, o.voxel_length, ctx);
      return fuse_rgbd_frames(frames, calibration, poses, t, fusing);
    }
    RgbdTrackingOptions tracking{.tsdf = t, .tracking = o.tracking};
    tracking.odometry.photometric_weight = o.colour.empty() ? 0.0 : o.photometric_weight;
    return track_and_fuse_rgbd_frames(frames, calibration, tracking, fusing);
  }();
  report_frames(fused, ctx);
  if (!o.trajectory_out.empty()) {
    std::vector<ScanPose> trajectory;
    for (const RgbdFrameReport& f : fused.frames) {
      if (f.fused) trajectory.push_back({f.depth, f.camera_to_world});
    }
    write_pose_text(o.trajectory_out, trajectory);  // a read-only file is refused, as for OUT
  }
  // The last message says what was fused (cloudforge fuse prints it).
  const std::string done = std::to_string(frames.size() - fused.lost()) + " of " +
                           std::to_string(frames.size()) + " frames fused, " +
                           std::to_string(fused.volume.block_count()) + " blocks";
  ctx.progress.update(0.92, done);
  const auto said_empty = [&](std::size_t size) {
    if (size == 0) {
      std::ostringstream voxel;
      voxel << o.voxel_length;
      detail::warn(ctx, "the fused volume holds no surface: is the voxel (" + voxel.str() +
                            " m) far larger than the scene, or the depth scale wrong?");
    }
  };
  if (o.output == FusionOutput::Points) {
    PointCloud points = fused.volume.extract_points();
    said_empty(points.size());
    ctx.progress.update(1, done);  // a final message is never throttled
    return Data::of(std::move(points));
  }
  TriangleMesh mesh = fused.volume.extract_mesh();
  said_empty(mesh.triangles.size());
  if (o.texture == FrameTexture::None || mesh.triangles.empty()) {
    ctx.progress.update(1, done);
    return Data::of(std::move(mesh));
  }
  ctx.progress.update(
      0.95,
      "texturing from " + std::to_string(std::min(o.texture_views, frames.size())) + " views");
  std::optional<Image> atlas =
      texture_from_frames(mesh, frames, fused.frames, calibration.depth,
                          {.mode = o.texture, .max_views = o.texture_views});
  ctx.progress.update(1, done + ", textured");
  return atlas ? Data::of(std::move(mesh), std::move(*atlas)) : Data::of(std::move(mesh));
}

StageDefinition fusion_stage() {
  StageParams<FusionStageOptions> p;
  p.add("depth", &FusionStageOptions::depth, "",
        "Depth images, a file pattern (frames/*_depth.png: * and ? in the file name), fused in "
        "name order: 16-bit PNG/TIFF/PGM or 32-bit float TIFF")
      .no_default();
  p.add("colour", &FusionStageOptions::colour, "",
        "Colour images, a pattern matching as many files, paired in name order (\"\" = none); "
        "each the size of its depth image");
  p.add_path("intrinsics", &FusionStageOptions::intrinsics,
             "Calibration: PCL's intrinsics XML or Open3D's camera intrinsic JSON");
  p.add("poses", &FusionStageOptions::poses, "",
        "Camera -> world pose of each frame, in frame order: .json (registration.multiway's) "
        "or 4x4 text blocks (\"\" = track the camera from the first frame)");
  p.add("tracking", &FusionStageOptions::tracking, kRgbdTrackingNames,
        "Without poses: each frame registered to the last frame (frame_to_frame) or to the "
        "model ray-cast at the last pose (frame_to_model, 5x the cost); lost frames are left out");
  p.add("photometric_weight", &FusionStageOptions::photometric_weight, "",
        "Weight of the colour term of the tracking's odometry when colour images are given (0 = "
        "geometry only)")
      .at_least(0);
  p.add("trajectory_out", &FusionStageOptions::trajectory_out, "",
        "Write each fused frame's camera -> world pose here, as 4x4 text blocks (\"\" = do not)");
  p.add("voxel_length", &FusionStageOptions::voxel_length, "m", "Edge of one TSDF voxel").above(0);
  p.add("sdf_trunc", &FusionStageOptions::sdf_trunc, "m",
        "Truncation distance of the signed distance (at least voxel_length)")
      .above(0);
  p.add("depth_scale", &FusionStageOptions::depth_scale, "m",
        "Metres per depth unit (0 = the calibration's, else 0.001 for 16-bit, 1 for float)")
      .at_least(0);
  p.add("max_depth", &FusionStageOptions::max_depth, "m",
        "Deeper pixels are ignored (0 = no limit; tracking then sees up to 4 m)")
      .at_least(0);
  p.add("allocation_stride", &FusionStageOptions::allocation_stride, "px",
        "Blocks allocated along every n-th pixel's ray (4: Open3D's default, a little faster, "
        "may miss thin parts)")
      .in(1, 64);
  p.add("max_memory_gib", &FusionStageOptions::max_memory_gib, "GiB",
        "Refuse a frame that would take the volume beyond this (meshing needs as much again)")
      .above(0)
      .at_most(1 << 20);
  p.add("output", &FusionStageOptions::output, kFusionOutputNames,
        "mesh: the zero level set with coloured vertices; points: one coloured point per voxel "
        "crossing");
  p.add("texture", &FusionStageOptions::texture, kFrameTextureNames,
        "Project the colour frames onto the mesh: vertex_colors (sharper than the volume's), "
        "atlas (a UV texture image, written by the OBJ and glTF writers), none (the volume's "
        "colours)");
  p.add("texture_views", &FusionStageOptions::texture_views, "",
        "Frames used for texturing, at most, evenly spaced along the sequence")
      .in(1, 1000);
  StageDefinition s = detail::bound_stage(
      "rgbd.fuse",
      "Fuse a sequence of depth (+ colour) frames into one TSDF volume (hashed 8^3 blocks), at "
      "given poses or tracking the camera, and mesh it",
      p, [](const std::vector<Data>&, const FusionStageOptions& o, StageContext& ctx) {
        return fuse_frames(o, ctx);
      });
  s.kind = StageKind::Reader;
  s.input_patterns = {"depth", "colour", "poses"};
  s.output_files = {"trajectory_out"};
  s.output = kPointCloud | kMesh;
  s.output_for = [p](const ParamValues& v) {
    return p.fill(v.json()).output == FusionOutput::Mesh ? PortTypes{kMesh}
                                                         : PortTypes{kPointCloud};
  };
  s.check = [](const ParamValues& v) {
    std::vector<ParamProblem> out;
    if (v.text("depth").empty()) out.push_back({"depth", "must name the depth images", {}});
    if (v.text("texture") != "none" && v.text("colour").empty()) {
      out.push_back({"texture", "needs colour images", {"colour"}});
    }
    if (v.text("texture") != "none" && v.text("output") == "points") {
      out.push_back({"texture", "is for a mesh output", {"output"}});
    }
    if (v.number("sdf_trunc") < v.number("voxel_length")) {
      out.push_back({"sdf_trunc", "must be at least voxel_length", {"voxel_length"}});
    }
    return out;
  };
  return s;
}

struct TextureStageOptions {
  std::string colour;      // a file pattern, one image per pose, in name order
  std::string intrinsics;  // the camera of the images
  std::string poses;       // camera -> world per image (read when the stage runs)
  FrameTexture texture = FrameTexture::Atlas;
  std::size_t texture_views = 24;
};

// The images as frames at the file's poses (all "fused"), for texture_from_frames.
Data texture_mesh(const TriangleMesh& in, const TextureStageOptions& o) {
  const std::vector<std::string> colour = match_files(o.colour);
  const Image first = read_image(colour[0]);
  const RgbdCalibration calibration =
      read_rgbd_calibration(o.intrinsics, {.width = first.width, .height = first.height});
  // The colour camera when the file has both, else its only one.
  const PinholeIntrinsics k = calibration.colour.value_or(calibration.depth);
  const std::vector<Eigen::Isometry3d> poses = read_frame_poses(o.poses, colour, o.colour);
  std::vector<RgbdFrameFiles> files;
  std::vector<RgbdFrameReport> frames;
  for (std::size_t i = 0; i < colour.size(); ++i) {
    files.push_back({"", colour[i]});
    frames.push_back({.depth = colour[i], .camera_to_world = poses[i]});
  }
  TriangleMesh mesh = in;
  std::optional<Image> atlas = texture_from_frames(
      mesh, files, frames, k, {.mode = o.texture, .max_views = o.texture_views});
  return atlas ? Data::of(std::move(mesh), std::move(*atlas)) : Data::of(std::move(mesh));
}

StageDefinition texture_stage() {
  StageParams<TextureStageOptions> p;
  p.add("colour", &TextureStageOptions::colour, "",
        "Colour images, a file pattern (frames/*_rgb.png), in name order, one per pose")
      .no_default();
  p.add_path("intrinsics", &TextureStageOptions::intrinsics,
             "Their camera: PCL's intrinsics XML (its <rgb> camera when given) or Open3D's JSON");
  p.add("poses", &TextureStageOptions::poses, "",
        "Camera -> world pose per image: .json or 4x4 text blocks (e.g. rgbd.fuse's "
        "trajectory_out, written earlier in the same pipeline)")
      .no_default();
  p.add("texture", &TextureStageOptions::texture, kFrameTextureNames,
        "atlas: a UV texture image (kept for the OBJ and glTF writers); vertex_colors: one colour "
        "per vertex; none: the mesh unchanged");
  p.add("texture_views", &TextureStageOptions::texture_views, "",
        "Images used, at most, evenly spaced along the sequence")
      .in(1, 1000);
  StageDefinition s = detail::bound_stage(
      "rgbd.texture",
      "Project calibrated colour images onto a mesh: a UV texture atlas (best-facing visible "
      "view per face, seams levelled) or per-vertex colours; occluded faces take no colour",
      p, [](const std::vector<Data>& in, const TextureStageOptions& o, StageContext& ctx) {
        Data out = texture_mesh(*in.at(0).mesh, o);
        ctx.progress.update(1, out.texture ? "atlas " + std::to_string(out.texture->width) + " x " +
                                                 std::to_string(out.texture->height)
                                           : "vertex colours");
        return out;
      });
  s.inputs = {{"in", kMesh, false}};
  s.output = kMesh;
  s.input_patterns = {"colour", "poses"};
  s.check = [](const ParamValues& v) {
    std::vector<ParamProblem> out;
    if (v.text("colour").empty()) out.push_back({"colour", "must name the colour images", {}});
    if (v.text("poses").empty()) out.push_back({"poses", "must name the pose file", {}});
    return out;
  };
  return s;
}

}  // namespace

void register_rgbd_fusion_stages(StageRegistry& r) {
  r.add(fusion_stage());
  r.add(texture_stage());
}

}  // namespace cloudforge::pipeline
