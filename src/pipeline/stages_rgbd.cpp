// RGB-D stages: a depth image (+ colour image + calibration file) read as an organized coloured
// cloud, and an organized cloud written back as a depth image.
#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "cloudforge/core/error.hpp"
#include "cloudforge/io/image/image_io.hpp"
#include "cloudforge/pipeline/registry.hpp"
#include "cloudforge/rgbd/intrinsics.hpp"
#include "cloudforge/rgbd/rgbd_to_cloud.hpp"
#include "pipeline/stage_helpers.hpp"

namespace cloudforge::pipeline {
namespace {

struct RgbdReaderOptions {
  std::string filename;    // the depth image
  std::string colour;      // "" = no colour
  std::string intrinsics;  // intrinsics.xml or Open3D's camera JSON
  double depth_scale = 0;  // metres per unit; 0 = the calibration file's, else the image type's
  double max_depth = 0;    // metres; 0 = no limit
};

PointCloud read_rgbd_frame(const RgbdReaderOptions& o) {
  const Image depth = read_image(o.filename, {.max_pixels = kMaxFramePixels});
  const RgbdCalibration calibration =
      read_rgbd_calibration(o.intrinsics, {.width = depth.width, .height = depth.height});
  RgbdOptions r{.max_depth = o.max_depth};
  if (o.depth_scale > 0) {
    r.depth_scale = o.depth_scale;
  } else if (calibration.depth_scale && depth.type == PixelType::UInt16) {
    r.depth_scale = calibration.depth_scale;
  }
  std::optional<Image> colour;
  if (!o.colour.empty()) {
    colour = read_image(o.colour, {.max_pixels = kMaxFramePixels});
    // Same size: the colour of the depth pixel itself (PCL's grabber); else the colour camera.
    if ((colour->width != depth.width || colour->height != depth.height) && calibration.colour) {
      r.colour_intrinsics = *calibration.colour;
    }
  }
  try {
    return rgbd_to_cloud(depth, colour ? &*colour : nullptr, calibration.depth, r);
  } catch (const InvalidArgument& e) {
    // The frame's files, not an option, are at fault: the colour image for its own problems.
    const bool colour_fault = e.option().starts_with("colour");
    throw IoError(colour_fault ? o.colour : o.filename, e.what());
  }
}

StageDefinition rgbd_reader() {
  StageParams<RgbdReaderOptions> p;
  p.add_path("filename", &RgbdReaderOptions::filename,
             "Depth image: 16-bit PNG/TIFF/PGM (units of depth_scale, millimetres by default) or "
             "32-bit float TIFF or OpenEXR (metres)");
  // A plain string, not a path parameter: "" (no colour) is a valid value.
  p.add("colour", &RgbdReaderOptions::colour, "",
        "Colour image (PNG, JPEG, TIFF; \"\" = none), the depth image's size or the "
        "calibration's colour camera's");
  p.add_path("intrinsics", &RgbdReaderOptions::intrinsics,
             "Calibration: PCL's intrinsics XML (<depth>, <rgb>, z_multiplication_factor) or "
             "Open3D's camera intrinsic JSON");
  p.add("depth_scale", &RgbdReaderOptions::depth_scale, "m",
        "Metres per depth unit (0 = the calibration's, else 0.001 for 16-bit, 1 for float)")
      .at_least(0);
  p.add("max_depth", &RgbdReaderOptions::max_depth, "m", "Deeper pixels are invalid (0 = no limit)")
      .at_least(0);
  StageDefinition s = detail::bound_stage(
      "readers.rgbd",
      "Read a depth image (+ colour) with its intrinsics as an organized coloured cloud, NaN "
      "where the depth is missing",
      std::move(p), [](const std::vector<Data>&, const RgbdReaderOptions& o, StageContext& ctx) {
        PointCloud c = read_rgbd_frame(o);
        const auto valid = static_cast<std::size_t>(std::count_if(
            c.points.begin(), c.points.end(), [](const auto& q) { return is_finite(q); }));
        // A wrong depth scale or max_depth makes every pixel invalid: said, not silent.
        if (valid == 0) detail::warn(ctx, o.filename + ": no pixel has a valid depth");
        ctx.progress.update(1, std::to_string(c.width) + " x " + std::to_string(c.height) + ", " +
                                   std::to_string(valid) + " valid");
        return Data::of(std::move(c));
      });
  s.kind = StageKind::Reader;
  s.input_patterns = {"colour"};  // a file name: checked with the pipeline's other files
  s.extensions = {".png", ".tif", ".tiff", ".pgm", ".exr"};
  s.output = kPointCloud;
  return s;
}

struct DepthWriterOptions {
  std::string filename;
  double depth_scale = 0.001;  // metres per unit of the 16-bit image
  bool force = false;
};

StageDefinition depth_image_writer() {
  StageParams<DepthWriterOptions> p;
  p.add_path("filename", &DepthWriterOptions::filename,
             "Depth image to write: .png or .tif 16-bit (units of depth_scale), .tif float when "
             "depth_scale is 0 (metres), .exr always float metres");
  p.add("depth_scale", &DepthWriterOptions::depth_scale, "m",
        "Metres per unit of a 16-bit image (0: a float TIFF in metres)")
      .at_least(0);
  p.add("force", &DepthWriterOptions::force, "", "Replace a read-only target file");
  StageDefinition s = detail::bound_stage(
      "writers.depth_image",
      "Write an organized cloud's depth (z in its sensor frame) as a depth image (atomically)",
      std::move(p),
      [](const std::vector<Data>& in, const DepthWriterOptions& o, StageContext& ctx) {
        DepthImageOptions d;
        const bool exr = std::filesystem::path(o.filename).extension() == ".exr";
        if (o.depth_scale == 0 || exr) {  // EXR holds float samples only
          d.type = PixelType::Float32;
        } else {
          d.depth_scale = o.depth_scale;
        }
        const PointCloud& c = *in.at(0).cloud;
        const Image depth = cloud_to_depth_image(c, d);
        if (d.type == PixelType::UInt16) {
          // Depths beyond 65535 units are stored as 0 (missing): say how many were lost.
          std::size_t kept = 0, valid = 0;
          const auto* units = reinterpret_cast<const std::uint16_t*>(depth.data.data());
          for (std::size_t i = 0; i < c.size(); ++i) {
            kept += units[i] != 0;
            valid += is_finite(c.points[i]);
          }
          if (kept < valid) {
            detail::warn(ctx, std::to_string(valid - kept) +
                                  " valid points are stored as missing (behind the sensor, or "
                                  "deeper than 65535 units of depth_scale)");
          }
        }
        write_image(o.filename, depth, {.force = o.force});
        return in.at(0);
      });
  s.kind = StageKind::Writer;
  s.extensions = {".png", ".tif", ".tiff", ".exr"};
  s.inputs = {{"in", kPointCloud, false}};
  s.output = kPointCloud;
  return s;
}

}  // namespace

void register_rgbd_stages(StageRegistry& r) {
  r.add(rgbd_reader());
  r.add(depth_image_writer());
}

}  // namespace cloudforge::pipeline
