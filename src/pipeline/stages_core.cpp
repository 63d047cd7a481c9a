// Stages over the core types: merge, rigid transform, synthetic scans, and a delay for demos
// and tests of the live monitor and of --resume.
#include <chrono>
#include <thread>

#include "cloudforge/core/concatenate.hpp"
#include "cloudforge/core/error.hpp"
#include "cloudforge/core/transform.hpp"
#include "cloudforge/pipeline/registry.hpp"
#include "cloudforge/synth/range_scanner.hpp"

namespace cloudforge::pipeline {
namespace {

StageDefinition merge_stage() {
  StageDefinition s;
  s.name = "filters.merge";
  s.description =
      "Concatenate point clouds, or meshes (every array any input has is kept, filled where "
      "missing)";
  s.inputs = {{"in", kPointCloud | kMesh, true}};
  s.output = kPointCloud | kMesh;  // the inputs' type (validation refuses a mix)
  s.run = [](const std::vector<Data>& in, const ParamValues&, StageContext& ctx) {
    std::vector<std::string> notes;
    Data out;
    if (in.at(0).mesh) {
      std::vector<const TriangleMesh*> meshes;
      for (const Data& d : in) meshes.push_back(d.mesh.get());
      MeshMergeResult r = merge_meshes(meshes);
      notes = std::move(r.notes);
      out = Data::of(std::move(r.mesh));
    } else {
      std::vector<const PointCloud*> clouds;
      for (const Data& d : in) clouds.push_back(d.cloud.get());
      MergeResult r = merge_clouds(clouds);
      notes = std::move(r.notes);
      out = Data::of(std::move(r.cloud));
    }
    for (const std::string& n : notes) {
      if (ctx.warn) ctx.warn(n);
    }
    return out;
  };
  return s;
}

StageDefinition mesh_to_points_stage() {
  StageDefinition s;
  s.name = "mesh.to_points";
  s.description =
      "A mesh's vertices (with their normals, colours, fields) as a point cloud: drops the faces";
  s.inputs = {{"in", kMesh, false}};
  s.output = kPointCloud;
  s.run = [](const std::vector<Data>& in, const ParamValues&, StageContext&) {
    return Data::of(in.at(0).mesh->to_point_cloud());
  };
  return s;
}

StageDefinition transform_stage() {
  StageDefinition s;
  s.name = "filters.transform";
  s.description = "Apply a rigid transform (row-major 4x4) to a cloud or mesh";
  s.inputs = {{"in", kPointCloud | kMesh, false}};
  s.output = kPointCloud | kMesh;
  s.params = {
      matrix4_param("matrix", "Row-major 4x4 rigid transform (rotation must be orthonormal)")};
  s.output_for = nullptr;  // same type as the input
  s.run = [](const std::vector<Data>& in, const ParamValues& p, StageContext&) {
    const std::vector<double> m = p.numbers("matrix");
    Eigen::Matrix4d mat;
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) mat(r, c) = m[static_cast<std::size_t>(r * 4 + c)];
    }
    const Eigen::Matrix3d rot = mat.topLeftCorner<3, 3>();
    if (!(rot * rot.transpose()).isIdentity(1e-6) || mat.row(3) != Eigen::RowVector4d(0, 0, 0, 1)) {
      throw InvalidArgument("matrix",
                            "is not a rigid transform (orthonormal rotation, last row 0 0 0 1)");
    }
    RigidTransform t = RigidTransform::Identity();
    t.linear() = rot;
    t.translation() = mat.topRightCorner<3, 1>();
    if (in.at(0).mesh) {
      TriangleMesh mesh = *in[0].mesh;
      transform_in_place(mesh, t);
      return Data::of(std::move(mesh));
    }
    PointCloud cloud = *in[0].cloud;
    transform_in_place(cloud, t);
    return Data::of(std::move(cloud));
  };
  return s;
}

StageDefinition delay_stage() {
  StageDefinition s;
  s.name = "filters.delay";
  s.description =
      "Pass the input through unchanged after a delay (demos, monitor and resume tests)";
  s.inputs = {{"in", kPointCloud | kMesh, false}};
  s.output = kPointCloud | kMesh;
  s.params = {
      with_range(number_param("seconds", 1.0, "s", "How long to wait"), 0, false, 3600, false)};
  s.run = [](const std::vector<Data>& in, const ParamValues& p, StageContext& ctx) {
    const auto total = std::chrono::duration<double>(p.number("seconds"));
    const auto start = std::chrono::steady_clock::now();
    for (;;) {
      ctx.progress.check_cancelled();
      const auto elapsed = std::chrono::steady_clock::now() - start;
      if (elapsed >= total) break;
      ctx.progress.update(std::chrono::duration<double>(elapsed) / total, "waiting");
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return in.at(0);
  };
  return s;
}

StageDefinition range_scan_stage() {
  StageDefinition s;
  s.name = "synth.range_scan";
  s.description =
      "Ray-cast the built-in sample scene into an organized noisy scan with a known pose";
  s.kind = StageKind::Reader;
  s.adds_attributes = {"normals", "colors", "intensity", "object"};
  s.params = {
      with_range(integer_param("view", 0, "", "Which of `views` viewpoints around the scene"), 0,
                 false, 359, false),
      with_range(integer_param("views", 3, "", "Number of viewpoints the scene is seen from"), 1,
                 false, 360, false),
      with_range(integer_param("width", 320, "px", "Scan width"), 1, false, 20000, false),
      with_range(integer_param("height", 240, "px", "Scan height"), 1, false, 20000, false),
      with_range(number_param("fov", 70.0, "deg", "Horizontal field of view"), 1, false, 179,
                 false),
      with_range(number_param("noise", 0.002, "m", "Range noise sigma"), 0, false, 1, false),
      with_range(integer_param("seed", 1, "", "Noise seed"), 0, false, std::nullopt, false),
  };
  s.output_for = [](const ParamValues&) { return PortTypes{kPointCloud}; };
  s.run = [](const std::vector<Data>&, const ParamValues& p, StageContext&) {
    const auto views = static_cast<std::size_t>(p.integer("views"));
    const auto view = static_cast<std::size_t>(p.integer("view"));
    if (view >= views)
      throw InvalidArgument("view", "must be < views (" + std::to_string(views) + ")");
    RangeScanOptions o;
    o.width = static_cast<std::uint32_t>(p.integer("width"));
    o.height = static_cast<std::uint32_t>(p.integer("height"));
    o.horizontal_fov_deg = p.number("fov");
    o.noise_sigma = p.number("noise");
    o.seed = static_cast<std::uint64_t>(p.integer("seed"));
    o.sensor_to_world = sample_scene_viewpoints(views)[view];
    return Data::of(scan_sample_scene(o));
  };
  return s;
}

}  // namespace

void register_core_stages(StageRegistry& r) {
  r.add(merge_stage());
  r.add(mesh_to_points_stage());
  r.add(transform_stage());
  r.add(delay_stage());
  r.add(range_scan_stage());
}

}  // namespace cloudforge::pipeline
