// Synthetic data stages: the built-in scene scanned as a sensor would, and its true surface and
// poses, so that a pipeline can be measured against ground truth with no data files.
#include <cmath>

#include "cloudforge/core/concatenate.hpp"
#include "cloudforge/core/named_values.hpp"
#include "cloudforge/io/poses.hpp"
#include "cloudforge/pipeline/registry.hpp"
#include "cloudforge/surface/organized_mesh.hpp"
#include "cloudforge/synth/range_scanner.hpp"
#include "pipeline/stage_helpers.hpp"

namespace cloudforge::pipeline {
namespace {

enum class ScanFrame { World, Scanner };
constexpr NamedValue<ScanFrame> kScanFrameNames[] = {{ScanFrame::World, "world"},
                                                     {ScanFrame::Scanner, "scanner"}};

// The scanner's options plus which of `views` viewpoints around the scene it stands at.
struct RangeScanStageOptions : RangeScanOptions {
  std::size_t view = 0;
  std::size_t views = 3;
  ScanFrame frame = ScanFrame::World;
  bool true_normals = true;
};

StageDefinition range_scan_stage() {
  using Scan = RangeScanStageOptions;
  StageParams<Scan> p;
  p.add("view", &Scan::view, "", "Which of `views` viewpoints around the scene").in(0, 359);
  p.add("views", &Scan::views, "", "Number of viewpoints the scene is seen from").in(1, 360);
  p.add("width", &Scan::width, "px", "Scan width").in(1, 20000);
  p.add("height", &Scan::height, "px", "Scan height").in(1, 20000);
  p.add("fov", &Scan::horizontal_fov_deg, "deg", "Horizontal field of view").in(1, 179);
  p.add("noise", &Scan::noise_sigma, "m", "Range noise sigma").in(0, 1);
  p.add("outliers", &Scan::outlier_fraction, "",
        "Fraction of the returns at a false range, 0.3 to 1 times the true one (dust, mixed "
        "pixels)")
      .in(0, 1);
  p.add("seed", &Scan::seed, "", "Noise and outlier seed");
  p.add("frame", &Scan::frame, kScanFrameNames,
        "world: points in scene coordinates (the pose known); scanner: in the levelled "
        "scanner's own frame (z up, x ahead), the pose unknown to what follows, as real scans");
  p.add("normals", &Scan::true_normals, "",
        "Give each point the true surface normal (false: none, as a real scanner)");
  StageDefinition s = detail::bound_stage(
      "synth.range_scan",
      "Ray-cast the built-in sample scene into an organized noisy scan with a known pose (or, "
      "in the scanner's frame, an unknown one)",
      p,
      [](const std::vector<Data>&, Scan o, StageContext&) {
        o.sensor_to_world = sample_scene_viewpoints(o.views)[o.view];
        PointCloud scan = scan_sample_scene(o);
        if (o.frame == ScanFrame::Scanner) to_scanner_frame(scan);
        if (!o.true_normals) scan.normals.clear();
        return Data::of(std::move(scan));
      },
      detail::OptionsCheck<Scan>([](const Scan& o) {
        std::vector<ParamProblem> out;
        if (o.view >= o.views) {
          out.push_back(
              {"view", "view must be < views (" + std::to_string(o.views) + ")", {"views"}});
        }
        return out;
      }));
  s.kind = StageKind::Reader;
  s.adds_attributes = {"normals", "colors", "intensity", "object"};
  s.output_for = [](const ParamValues&) { return PortTypes{kPointCloud}; };
  return s;
}

struct SceneTruthOptions {
  std::size_t views = 3;
  std::uint32_t width = 640;
  std::uint32_t height = 480;
  double horizontal_fov_deg = 70.0;
  std::string poses_out;  // a JSON pose file (scanner frame -> world); "" = none
};

// The part of the scene `views` noise-free scans see, meshed per scan in world coordinates: the
// true surface a reconstruction from synth.range_scan is measured against.
TriangleMesh scene_truth_mesh(const SceneTruthOptions& o, std::vector<ScanPose>& poses) {
  std::vector<TriangleMesh> meshes;
  const std::vector<Eigen::Isometry3d> viewpoints = sample_scene_viewpoints(o.views);
  for (std::size_t v = 0; v < o.views; ++v) {
    RangeScanOptions scan{.width = o.width,
                          .height = o.height,
                          .horizontal_fov_deg = o.horizontal_fov_deg,
                          .noise_sigma = 0.0,
                          .sensor_to_world = viewpoints[v]};
    // Depth edges (an object against the wall behind it) are cut, not bridged: an edge may span
    // 16 pixels' angle at its depth (grazing floor), and none may lie along a viewing ray.
    const double pixel_angle = o.horizontal_fov_deg * M_PI / 180.0 / o.width;
    OrganizedMeshOptions mesh{.max_edge_length_per_depth = 16 * pixel_angle, .shadow_angle_deg = 5};
    meshes.push_back(std::move(organized_fast_mesh(scan_sample_scene(scan), mesh).mesh));
    poses.push_back({"scan " + std::to_string(v), level_scanner_frame(viewpoints[v])});
  }
  std::vector<const TriangleMesh*> parts;
  for (const TriangleMesh& m : meshes) parts.push_back(&m);
  return merge_meshes(parts).mesh;
}

StageDefinition scene_truth_stage() {
  using Truth = SceneTruthOptions;
  StageParams<Truth> p;
  p.add("views", &Truth::views, "", "Viewpoints, as synth.range_scan's `views`").in(1, 360);
  p.add("width", &Truth::width, "px", "Width of each noise-free scan").in(2, 20000);
  p.add("height", &Truth::height, "px", "Height of each noise-free scan").in(2, 20000);
  p.add("fov", &Truth::horizontal_fov_deg, "deg", "Horizontal field of view").in(1, 179);
  p.add("poses_out", &Truth::poses_out, "",
        "Write each view's true pose (synth.range_scan's scanner frame -> scene), named "
        "\"scan I\" as registration.multiway's poses_out, to this JSON file (empty = do not)");
  StageDefinition s = detail::bound_stage(
      "synth.scene_truth",
      "The true surface of the built-in scene where `views` viewpoints see it (a mesh of "
      "noise-free scans, scene coordinates) and the true scan poses: ground truth for "
      "`cloudforge compare`",
      p, [](const std::vector<Data>&, const Truth& o, StageContext&) {
        std::vector<ScanPose> poses;
        TriangleMesh truth = scene_truth_mesh(o, poses);
        if (!o.poses_out.empty()) write_pose_json(o.poses_out, poses);
        return Data::of(std::move(truth));
      });
  s.kind = StageKind::Reader;
  s.output = kMesh;
  s.output_for = [](const ParamValues&) { return PortTypes{kMesh}; };
  s.output_files = {"poses_out"};
  return s;
}

}  // namespace

void register_synth_stages(StageRegistry& r) {
  r.add(range_scan_stage());
  r.add(scene_truth_stage());
}

}  // namespace cloudforge::pipeline
