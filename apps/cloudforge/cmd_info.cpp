// `cloudforge info FILE...`: what a file holds (format, fields, layout, validity, geometry).
#include <cstdio>
#include <iostream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "cli_context.hpp"
#include "cloudforge/core/error.hpp"
#include "cloudforge/io/io.hpp"
#include "cloudforge/io/pcd/pcd.hpp"
#include "cloudforge/io/ply/ply.hpp"
#include "cloudforge/stats/cloud_summary.hpp"

namespace cloudforge::cli {
namespace {

struct InfoOptions {
  std::vector<std::string> files;
  bool json = false;
  std::size_t spacing_samples = 2000;
};

struct FileReport {
  std::string path;
  FileDescription description;
  CloudSummary summary;
  std::size_t triangles = 0;
  bool is_mesh = false;
  bool organized = false;
  bool positions = true;  // false for a PCD without x y z (descriptors only), as PCL reads it
  std::uint32_t width = 0, height = 0;
  std::vector<std::string> arrays;  // optional arrays present: normals, colors, ...
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  // the global shift (docs/FORMATS.md)
};

// True when a PLY's x y z hold more digits than float, so read as a cloud it may be shifted.
bool has_wide_positions(const FileDescription& d) {
  for (const FieldInfo& f : d.fields) {
    if ((f.name == "x" || f.name == "y" || f.name == "z") && !f.is_list &&
        f.type != ScalarType::Float32 && scalar_size(f.type) >= 4) {
      return true;
    }
  }
  return false;
}

FileReport inspect(const std::string& path, const InfoOptions& o, const GlobalOptions& g) {
  FileReport r;
  r.path = path;
  ProgressBar bar("reading " + path, g.quiet);
  PointCloud cloud;
  const FileFormat format = detect_format(path);
  if (format == FileFormat::Ply || format == FileFormat::Obj || format == FileFormat::Gltf) {
    TriangleMesh mesh = read_mesh(path, &r.description, {.progress = bar.progress()});
    r.triangles = mesh.triangles.size();
    r.is_mesh = r.triangles > 0;
    if (!mesh.triangle_uvs.empty()) r.arrays.push_back("uvs");
    // Moved, not copied: info on a large PLY cloud holds it once.
    cloud = std::move(mesh).to_point_cloud();
    // A cloud of double coordinates: read again as a cloud, which keeps them exact (shifted).
    if (format == FileFormat::Ply && !r.is_mesh && has_wide_positions(r.description)) {
      cloud = read_ply_cloud(path, nullptr, {.progress = bar.progress()});
    }
  } else if (format == FileFormat::Pcd) {
    cloud = read_pcd(path, &r.description, {.progress = bar.progress(), .require_xyz = false});
    int xyz = 0;
    for (const FieldInfo& f : r.description.fields) {
      xyz += (f.name == "x" || f.name == "y" || f.name == "z") && f.count == 1;
    }
    r.positions = xyz == 3;
  } else {
    cloud = read_point_cloud(path, &r.description, {.progress = bar.progress()});
  }
  r.organized = cloud.is_organized();
  r.width = cloud.width;
  r.height = cloud.height;
  if (cloud.has_normals()) r.arrays.insert(r.arrays.begin(), "normals");
  if (cloud.has_colors())
    r.arrays.insert(r.arrays.begin() + (cloud.has_normals() ? 1 : 0), "colors");
  if (cloud.has_intensity()) r.arrays.push_back("intensity");
  for (const auto& e : cloud.extra) r.arrays.push_back(e.name);
  r.summary = summarize(cloud, {.spacing_samples = r.positions ? o.spacing_samples : 0});
  r.origin = cloud.origin;
  return r;
}

// Six significant digits; millimetres for a shifted cloud, whose coordinates are large.
std::string vec(const Eigen::Vector3d& v, bool shifted = false) {
  char buf[128];
  std::snprintf(buf, sizeof(buf), shifted ? "%.3f %.3f %.3f" : "%.6g %.6g %.6g", v.x(), v.y(),
                v.z());
  return buf;
}

bool is_shifted(const FileReport& r) {
  return (r.origin.array() != 0.0).any();
}

std::string field_list(const FileDescription& d) {
  std::string s;
  for (const FieldInfo& f : d.fields) {
    if (!s.empty()) s += ' ';
    s += f.name + ":" + std::string(scalar_name(f.type));
    if (f.count > 1) s += "[" + std::to_string(f.count) + "]";
    if (f.is_list) s += "(list)";
  }
  return s;
}

void print_text(const FileReport& r) {
  const FileDescription& d = r.description;
  const CloudSummary& s = r.summary;
  std::printf("%s\n", r.path.c_str());
  std::printf("  format     %s%s%s, %s\n", std::string(format_name(d.format)).c_str(),
              d.version.empty() ? "" : " ", d.version.c_str(),
              std::string(encoding_name(d.encoding)).c_str());
  if (r.is_mesh) {
    std::printf("  mesh       %zu vertices, %zu triangles (%zu faces in the file)\n", s.points,
                r.triangles, d.faces);
  }
  std::printf("  points     %zu", s.points);
  if (r.organized) std::printf(" (organized %u x %u)", r.width, r.height);
  if (r.positions) {
    std::printf("\n  valid      %zu finite, %zu NaN, %zu infinite\n", s.finite, s.nan, s.infinite);
  } else {
    std::printf("\n  positions  none (no x y z fields: a descriptor file)\n");
  }
  std::printf("  fields     %s\n", field_list(d).c_str());
  std::string arrays;
  for (const auto& a : r.arrays) arrays += (arrays.empty() ? "" : ", ") + a;
  std::printf("  attributes %s\n", arrays.empty() ? "(positions only)" : arrays.c_str());
  const bool shifted = is_shifted(r);
  if (shifted) {
    std::printf("  origin     %.17g %.17g %.17g (global shift: points are stored relative to it)\n",
                r.origin.x(), r.origin.y(), r.origin.z());
  }
  if (s.finite > 0) {
    std::printf("  bbox min   %s\n  bbox max   %s\n  extent     %s\n  centroid   %s\n",
                vec(s.min, shifted).c_str(), vec(s.max, shifted).c_str(),
                vec(s.max - s.min, shifted).c_str(), vec(s.centroid, shifted).c_str());
  }
  if (s.spacing_samples > 0) {
    std::printf("  spacing    %.6g (mean nearest-neighbour distance, %zu samples)\n",
                s.mean_spacing, s.spacing_samples);
  }
  for (const auto& c : d.comments) {
    if (!c.starts_with(" .PCD"))
      std::printf("  comment    %s\n", c.c_str());  // skip the magic line
  }
}

nlohmann::json to_json(const FileReport& r) {
  const FileDescription& d = r.description;
  const CloudSummary& s = r.summary;
  nlohmann::json fields = nlohmann::json::array();
  for (const FieldInfo& f : d.fields) {
    fields.push_back(
        {{"name", f.name}, {"type", scalar_name(f.type)}, {"count", f.count}, {"list", f.is_list}});
  }
  auto v3 = [](const Eigen::Vector3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); };
  nlohmann::json j = {{"file", r.path},         {"format", format_name(d.format)},
                      {"version", d.version},   {"encoding", encoding_name(d.encoding)},
                      {"points", s.points},     {"positions", r.positions},
                      {"finite", s.finite},     {"nan", s.nan},
                      {"infinite", s.infinite}, {"organized", r.organized},
                      {"width", r.width},       {"height", r.height},
                      {"fields", fields},       {"attributes", r.arrays},
                      {"comments", d.comments}};
  if (r.is_mesh || d.format == FileFormat::Obj || d.format == FileFormat::Ply ||
      d.format == FileFormat::Gltf) {
    j["vertices"] = s.points;
    j["triangles"] = r.triangles;
    j["faces"] = d.faces;
  }
  if (is_shifted(r)) j["origin"] = v3(r.origin);
  if (s.finite > 0) {
    j["bbox"] = {{"min", v3(s.min)}, {"max", v3(s.max)}};
    j["centroid"] = v3(s.centroid);
  }
  if (s.spacing_samples > 0) {
    j["mean_spacing"] = s.mean_spacing;
    j["spacing_samples"] = s.spacing_samples;
  }
  return j;
}

}  // namespace

Runner add_info_command(CLI::App& app, const GlobalOptions& global) {
  auto o = std::make_shared<InfoOptions>();
  CLI::App* sub = app.add_subcommand("info", "Describe point cloud and mesh files");
  sub->add_option("files", o->files, "Files to describe (.pcd .ply .obj .xyz .txt .csv .pts)")
      ->required();
  sub->add_flag("--json", o->json, "Print a JSON array, one object per file");
  sub->add_option("--spacing-samples", o->spacing_samples,
                  "Points sampled for the mean nearest-neighbour spacing (0 = skip)")
      ->capture_default_str();
  return [o, &global]() {
    int status = 0;
    nlohmann::json all = nlohmann::json::array();
    for (const std::string& path : o->files) {
      try {
        const FileReport r = inspect(path, *o, global);
        if (o->json)
          all.push_back(to_json(r));
        else
          print_text(r);
      } catch (const Error& e) {
        // One bad file does not hide the report on the others.
        print_error(e.what());
        status = 1;
      }
    }
    if (o->json) std::cout << all.dump(2) << "\n";
    return status;
  };
}

}  // namespace cloudforge::cli
