// `cloudforge compare A B`: how close two clouds or meshes are (distances both ways, Chamfer,
// Hausdorff, F-score, normal consistency), and A coloured by its distance to B on request.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>

#include <nlohmann/json.hpp>

#include "cli_context.hpp"
#include "cloudforge/core/error.hpp"
#include "cloudforge/core/transform.hpp"
#include "cloudforge/io/io.hpp"
#include "cloudforge/io/poses.hpp"
#include "cloudforge/stats/compare.hpp"
#include "cloudforge/stats/pose_error.hpp"
#include "registration_cli.hpp"
#include "write_flags.hpp"

namespace cloudforge::cli {
namespace {

struct CompareCliOptions {
  std::string a, b, distance_out, poses, true_poses;
  CompareOptions compare;
  bool json = false;
  WriteFlags write;
};

// A file as a mesh when it holds faces, else as a cloud.
struct Shape {
  std::optional<TriangleMesh> mesh;
  PointCloud cloud;
  ShapeRef ref() const { return mesh ? ShapeRef{.mesh = &*mesh} : ShapeRef{.cloud = &cloud}; }
  std::string what() const {
    return mesh ? "mesh, " + std::to_string(mesh->triangles.size()) + " triangles"
                : "cloud, " + std::to_string(cloud.size()) + " points";
  }
};

bool has_area(const TriangleMesh& m) {
  return std::any_of(m.triangles.begin(), m.triangles.end(), [&](const Triangle& t) {
    const Eigen::Vector3f a = m.vertices[t[0]];
    const float area = (m.vertices[t[1]] - a).cross(m.vertices[t[2]] - a).norm();
    return std::isfinite(area) && area > 0;
  });
}

Shape read_shape(const std::string& path) {
  Shape s;
  if (holds_mesh(path)) {
    TriangleMesh m = read_mesh(path);
    if (!m.triangles.empty()) {
      if (!has_area(m)) throw IoError(path, "no face of this mesh has an area to measure against");
      s.mesh = std::move(m);
      return s;
    }
    s.cloud = std::move(m).to_point_cloud();
  } else {
    s.cloud = read_point_cloud(path);
  }
  if (std::none_of(s.cloud.points.begin(), s.cloud.points.end(),
                   [](const Eigen::Vector3f& p) { return is_finite(p); })) {
    throw IoError(path, "has no finite point to measure");
  }
  return s;
}

nlohmann::json directed_json(const DirectedDistance& d) {
  return {{"points", d.summary.count},
          {"sampled", d.sampled},
          {"mean", d.summary.mean},
          {"rms", d.summary.rms},
          {"median", d.summary.median},
          {"p95", d.summary.p95},
          {"max", d.summary.max},
          {"within_threshold", d.within_threshold},
          {"normal_consistency", finite_or_null(d.normal_consistency)}};
}

void print_directed(const char* name, const DirectedDistance& d) {
  std::printf("  %s: %zu %s  mean %.6g  rms %.6g  median %.6g  p95 %.6g  max %.6g m\n", name,
              d.summary.count, d.sampled ? "samples" : "points", d.summary.mean, d.summary.rms,
              d.summary.median, d.summary.p95, d.summary.max);
}

// Estimated and true poses paired by scan name when every estimated name is a true one, else in
// order; both lists' names in that order.
struct PosePairs {
  std::vector<std::string> names;
  std::vector<Eigen::Isometry3d> estimated, truth;
};

PosePairs pair_poses(const std::string& est_path, const std::string& true_path) {
  const std::vector<ScanPose> est = read_pose_file(est_path), truth = read_pose_file(true_path);
  PosePairs out;
  for (std::size_t i = 0; i < est.size(); ++i) {
    out.names.push_back(est[i].scan.empty() ? "pose " + std::to_string(i) : est[i].scan);
    out.estimated.push_back(est[i].pose);
  }
  std::vector<std::string> names;
  for (const ScanPose& e : est) names.push_back(e.scan);
  auto paired = poses_for(truth, names);
  if (!paired) {
    throw UsageError("--poses " + est_path + " has " + std::to_string(est.size()) +
                     " poses and --true-poses " + true_path + " " + std::to_string(truth.size()) +
                     ", and their scan names do not pair them");
  }
  out.truth = std::move(*paired);
  return out;
}

nlohmann::json poses_json(const PosePairs& pairs, const PoseComparison& p) {
  nlohmann::json scans = nlohmann::json::array();
  for (std::size_t i = 0; i < p.scans.size(); ++i) {
    scans.push_back({{"scan", pairs.names[i]},
                     {"rotation_deg", p.scans[i].rotation_deg},
                     {"translation", p.scans[i].translation}});
  }
  return {{"scans", scans},
          {"max_rotation_deg", p.max_rotation_deg},
          {"max_translation", p.max_translation},
          {"rms_rotation_deg", p.rms_rotation_deg},
          {"rms_translation", p.rms_translation}};
}

void print_poses(const PosePairs& pairs, const PoseComparison& p) {
  std::printf("poses: %zu scans against the true ones (worlds aligned by the best rigid fit)\n",
              p.scans.size());
  for (std::size_t i = 0; i < p.scans.size(); ++i) {
    std::printf("  %s: rotation %.4f deg  translation %.2f mm\n", pairs.names[i].c_str(),
                p.scans[i].rotation_deg, p.scans[i].translation * 1000);
  }
  std::printf("  max rotation %.4f deg  max translation %.2f mm\n", p.max_rotation_deg,
              p.max_translation * 1000);
}

void print_report(const Comparison& c, const CompareCliOptions& o, const Shape& a, const Shape& b,
                  const std::optional<nlohmann::json>& poses) {
  if (o.json) {
    nlohmann::json j{{"a", o.a},
                     {"b", o.b},
                     {"a_to_b", directed_json(c.a_to_b)},
                     {"b_to_a", directed_json(c.b_to_a)},
                     {"chamfer", c.chamfer},
                     {"hausdorff", c.hausdorff},
                     {"threshold", c.threshold},
                     {"precision", c.precision},
                     {"recall", c.recall},
                     {"fscore", c.fscore},
                     {"normal_consistency", finite_or_null(c.normal_consistency)}};
    if (poses) j["poses"] = *poses;
    std::printf("%s\n", j.dump(2).c_str());
    return;
  }
  std::printf("compare: %s (%s) with %s (%s)\n", o.a.c_str(), a.what().c_str(), o.b.c_str(),
              b.what().c_str());
  print_directed("A to B", c.a_to_b);
  print_directed("B to A", c.b_to_a);
  std::printf("  chamfer %.6g m  hausdorff %.6g m\n", c.chamfer, c.hausdorff);
  std::printf("  F-score at %.6g m: %.4f (precision %.4f, recall %.4f)\n", c.threshold, c.fscore,
              c.precision, c.recall);
  if (std::isfinite(c.normal_consistency)) {
    std::printf("  normal consistency %.4f\n", c.normal_consistency);
  }
}

// A with a float `distance` per point (a mesh: per vertex) to B, for the viewer to colour by.
void write_distances(const std::string& path, const WriteOptions& w, const Shape& a, const Shape& b,
                     const Comparison& c) {
  const auto fill = [](AttributeMap& extra, const std::vector<double>& d) {
    Attribute& field = extra.add("distance", ScalarType::Float32, 1, d.size());
    for (std::size_t i = 0; i < d.size(); ++i) field.set(i, 0, d[i]);
  };
  if (a.mesh) {
    TriangleMesh m = *a.mesh;
    fill(m.vertex_extra, distances_to_shape(m.to_point_cloud(), b.ref()));
    write_mesh(path, m, w);
  } else {
    PointCloud cloud = a.cloud;
    fill(cloud.extra, c.a_to_b.distances);
    write_point_cloud(path, cloud, w);
  }
}

}  // namespace

Runner add_compare_command(CLI::App& app, const GlobalOptions& global) {
  auto o = std::make_shared<CompareCliOptions>();
  CLI::App* sub =
      app.add_subcommand("compare",
                         "How close A is to B (clouds or meshes): distances both ways, Chamfer, "
                         "Hausdorff, F-score, normal consistency");
  sub->add_option("a", o->a, "Cloud or mesh measured (a file with faces is a mesh)")->required();
  sub->add_option("b", o->b, "Cloud or mesh it is measured against")->required();
  sub->add_option("--samples", o->compare.mesh_samples,
                  "Points drawn uniformly over each mesh side's surface")
      ->capture_default_str()
      ->check(CLI::Range(std::size_t{1}, std::size_t{10000000}));  // 10M: ~0.9 GB
  sub->add_option("--seed", o->compare.seed, "Seed of those samples")->capture_default_str();
  sub->add_option("--threshold", o->compare.threshold,
                  "Metres, the F-score's distance (0 = 0.5% of the larger bounding-box diagonal)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1e9));
  sub->add_option("--distance-out", o->distance_out,
                  "Write A with a float `distance` field (per point, or per vertex of a mesh) "
                  "to B here");
  sub->add_option("--poses", o->poses,
                  "Estimated scan poses (registration.multiway's poses_out, JSON or 4x4 text): "
                  "report each scan's error against --true-poses and move A into B's frame by "
                  "the fit of the two worlds first");
  sub->add_option("--true-poses", o->true_poses,
                  "The true poses of the same scans (paired by scan name, else in order)");
  sub->add_flag("--json", o->json, "Print the report as JSON");
  add_write_flags(sub, o->write);
  return [o, &global]() {
    check_outputs({o->a, o->b}, {{"--distance-out", o->distance_out}});
    const std::string ext = std::filesystem::path(o->distance_out).extension().string();
    if (!o->distance_out.empty() && ext != ".ply" && ext != ".pcd") {
      throw UsageError("--distance-out " + o->distance_out +
                       ": the distance field needs a format with per-point fields (.ply, or .pcd "
                       "for a cloud)");
    }
    // Encoding problems are found before any work.
    const WriteOptions w =
        o->distance_out.empty() ? WriteOptions{} : write_options(o->write, o->distance_out, global);
    if (o->poses.empty() != o->true_poses.empty()) {
      throw UsageError("--poses and --true-poses go together");
    }
    Shape a = read_shape(o->a);
    const Shape b = read_shape(o->b);
    std::optional<nlohmann::json> poses;
    std::optional<PosePairs> pairs;
    std::optional<PoseComparison> pose_errors;
    if (!o->poses.empty()) {
      pairs = pair_poses(o->poses, o->true_poses);
      pose_errors = compare_poses(pairs->estimated, pairs->truth);
      poses = poses_json(*pairs, *pose_errors);
      if (a.mesh) {
        transform_in_place(*a.mesh, pose_errors->gauge);
      } else {
        transform_in_place(a.cloud, pose_errors->gauge);
      }
    }
    if (a.mesh && ext == ".pcd") {
      throw UsageError("--distance-out " + o->distance_out + ": A is a mesh; write it as .ply");
    }
    const Comparison c = compare_shapes(a.ref(), b.ref(), o->compare);
    if (!o->distance_out.empty()) write_distances(o->distance_out, w, a, b, c);
    if (pose_errors && !o->json) print_poses(*pairs, *pose_errors);
    print_report(c, *o, a, b, poses);
    return 0;
  };
}

}  // namespace cloudforge::cli
