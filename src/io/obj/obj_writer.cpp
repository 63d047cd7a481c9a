// Wavefront OBJ writer: shortest round-trip floats, text built in large chunks, atomic replace.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>

#include "cloudforge/core/error.hpp"
#include "cloudforge/io/image/image_io.hpp"
#include "cloudforge/io/obj/obj.hpp"
#include "io/atomic_file.hpp"
#include "io/global_shift.hpp"
#include "io/text_scan.hpp"

namespace cloudforge {
namespace {

using io::detail::append_number;

constexpr std::size_t kFlushBytes = std::size_t{1} << 20;

// Collects text and hands it to the file a megabyte at a time, checking for cancellation.
class ChunkedText {
 public:
  ChunkedText(io::detail::AtomicFile& file, const Progress& progress, std::size_t total_lines)
      : file_(file), progress_(progress), total_lines_(total_lines) {
    text_.reserve(kFlushBytes + 4096);
  }
  std::string& text() { return text_; }
  // Call after each line.
  void line_done() {
    ++lines_;
    if (text_.size() < kFlushBytes) return;
    flush();
    progress_.check_cancelled();
    progress_.update(static_cast<double>(lines_) / static_cast<double>(total_lines_),
                     "writing OBJ");
  }
  void flush() {
    file_.write(text_);
    text_.clear();
  }

 private:
  io::detail::AtomicFile& file_;
  const Progress& progress_;
  std::size_t total_lines_;
  std::size_t lines_ = 0;
  std::string text_;
};

void append_floats(std::string& out, std::initializer_list<float> values) {
  for (float value : values) {
    out.push_back(' ');
    append_number(out, value);
  }
}

void write_vertices(const TriangleMesh& mesh, const Eigen::Vector3d& origin, ChunkedText& out) {
  const bool colored = !mesh.vertex_colors.empty();
  const bool shifted = (origin.array() != 0.0).any();
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const Eigen::Vector3f& p = mesh.vertices[i];
    out.text() += 'v';
    if (shifted) {  // true coordinates of a shifted cloud
      for (int k = 0; k < 3; ++k) {
        out.text().push_back(' ');
        io::detail::append_coordinate(out.text(), origin[k], p[k]);
      }
    } else {
      // Above the shift threshold the float's exact value (as a double): the shortest float
      // text (4100000.2 for 4100000.25) reads back as another value in double-parsing tools.
      for (int k = 0; k < 3; ++k) {
        out.text().push_back(' ');
        if (std::fabs(p[k]) >= io::detail::kShiftThreshold) {
          append_number(out.text(), static_cast<double>(p[k]));
        } else {
          append_number(out.text(), p[k]);
        }
      }
    }
    if (colored) {
      // c / 255 as a float reads back to c after * 255 and rounding, for every byte value.
      const Rgb8 c = mesh.vertex_colors[i];
      append_floats(out.text(), {static_cast<float>(c.r) / 255.0f, static_cast<float>(c.g) / 255.0f,
                                 static_cast<float>(c.b) / 255.0f});
    }
    out.text() += '\n';
    out.line_done();
  }
}

void write_normals(const TriangleMesh& mesh, ChunkedText& out) {
  for (const Eigen::Vector3f& n : mesh.vertex_normals) {
    out.text() += "vn";
    append_floats(out.text(), {n.x(), n.y(), n.z()});
    out.text() += '\n';
    out.line_done();
  }
}

void write_uvs(const TriangleMesh& mesh, ChunkedText& out) {
  for (const Eigen::Vector2f& uv : mesh.triangle_uvs) {
    out.text() += "vt";
    append_floats(out.text(), {uv.x(), uv.y()});
    out.text() += '\n';
    out.line_done();
  }
}

// " v", " v/t", " v//n" or " v/t/n", all 1-based; normals share the vertex's index.
void append_corner(std::string& out, std::uint64_t vertex, std::uint64_t uv, bool has_uv,
                   bool has_normal) {
  out.push_back(' ');
  append_number(out, vertex + 1);
  if (has_uv) {
    out.push_back('/');
    append_number(out, uv + 1);
  } else if (has_normal) {
    out.push_back('/');
  }
  if (has_normal) {
    out.push_back('/');
    append_number(out, vertex + 1);
  }
}

void write_faces(const TriangleMesh& mesh, ChunkedText& out) {
  const bool has_uv = !mesh.triangle_uvs.empty();
  const bool has_normal = !mesh.vertex_normals.empty();
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    out.text() += 'f';
    for (std::size_t c = 0; c < 3; ++c) {
      append_corner(out.text(), mesh.triangles[t][c], 3 * t + c, has_uv, has_normal);
    }
    out.text() += '\n';
    out.line_done();
  }
}

// Infinities read back (`inf`); NaN is what other OBJ readers choke on.
bool finite(const Eigen::Vector3f& p) {
  return !p.hasNaN();
}

// The mesh without its NaN vertices (OBJ has no NaN), faces renumbered; throws when a face uses
// one. Returns how many were left out (0: `compact` is untouched).
std::size_t drop_non_finite(const TriangleMesh& mesh, TriangleMesh& compact) {
  const std::size_t bad = static_cast<std::size_t>(std::count_if(
      mesh.vertices.begin(), mesh.vertices.end(), [](auto& p) { return !finite(p); }));
  if (bad == 0) return 0;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    for (std::uint32_t v : mesh.triangles[t]) {
      if (!finite(mesh.vertices[v])) {
        throw InvalidArgument("mesh", "triangle " + std::to_string(t) + " uses vertex " +
                                          std::to_string(v) +
                                          ", whose coordinates are NaN; OBJ cannot store it");
      }
    }
  }
  constexpr std::uint32_t kDropped = std::numeric_limits<std::uint32_t>::max();
  std::vector<std::uint32_t> renumber(mesh.vertices.size(), kDropped);
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    if (!finite(mesh.vertices[i])) continue;
    renumber[i] = static_cast<std::uint32_t>(compact.vertices.size());
    compact.vertices.push_back(mesh.vertices[i]);
    if (!mesh.vertex_normals.empty()) compact.vertex_normals.push_back(mesh.vertex_normals[i]);
    if (!mesh.vertex_colors.empty()) compact.vertex_colors.push_back(mesh.vertex_colors[i]);
  }
  compact.triangles = mesh.triangles;
  for (Triangle& t : compact.triangles) {
    for (std::uint32_t& v : t) v = renumber[v];
  }
  compact.triangle_uvs = mesh.triangle_uvs;
  return bad;
}

// The material library and texture written beside the .obj, ready to be renamed into place.
struct MaterialFiles {
  std::string mtl_name, png_name;  // relative to the .obj's folder
  std::unique_ptr<io::detail::AtomicFile> mtl, png;
};

MaterialFiles prepare_material(const std::string& path, const TriangleMesh& mesh,
                               const ObjWriteOptions& options) {
  if (mesh.triangle_uvs.empty() || mesh.triangles.empty()) {
    throw InvalidArgument("texture", "needs a mesh with triangle_uvs");
  }
  const std::string name(options.material_name);
  const bool name_ok = !name.empty() && std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.';
  });
  if (!name_ok) {
    throw InvalidArgument("material_name",
                          "must be letters, digits, '_', '-' or '.', got '" + name + "'");
  }
  const std::filesystem::path target(path);
  const std::string stem = target.stem().string();
  if (stem.empty() || stem.find_first_of(" \t") != std::string::npos) {
    throw InvalidArgument("path",
                          "a textured OBJ needs a file name without spaces (mtllib and "
                          "map_Kd cannot quote them), got '" +
                              path + "'");
  }
  const std::vector<std::byte> png = encode_png(*options.texture);
  MaterialFiles files;
  files.mtl_name = stem + ".mtl", files.png_name = stem + ".png";
  const std::filesystem::path folder = target.parent_path();
  files.png = std::make_unique<io::detail::AtomicFile>(
      (folder / files.png_name).string(), io::detail::AtomicFileOptions{options.force});
  files.png->write(png.data(), png.size());
  files.mtl = std::make_unique<io::detail::AtomicFile>(
      (folder / files.mtl_name).string(), io::detail::AtomicFileOptions{options.force});
  files.mtl->write("# cloudforge\nnewmtl " + name +
                   "\nKa 1 1 1\nKd 1 1 1\nKs 0 0 0\nd 1\nillum 1\nmap_Kd " + files.png_name + "\n");
  return files;
}

}  // namespace

void write_obj(const std::string& path, const TriangleMesh& input, const ObjWriteOptions& options) {
  input.validate();
  const Progress& progress = options.progress;
  TriangleMesh compact;
  const std::size_t dropped = drop_non_finite(input, compact);
  const TriangleMesh& mesh = dropped > 0 ? compact : input;
  auto note = [&](const std::string& text) {
    if (options.notes) options.notes(text);
  };
  if (dropped > 0) {
    note(path + ": " + std::to_string(dropped) +
         " vertices with NaN coordinates (used by no face) are not written: OBJ cannot store "
         "them");
  }
  if (!input.vertex_extra.empty()) {
    std::string names;
    for (const auto& e : input.vertex_extra) names += (names.empty() ? "" : ", ") + e.name;
    note(path + ": OBJ cannot store the vertex fields " + names + "; they are not written");
  }
  MaterialFiles material;
  if (options.texture != nullptr) material = prepare_material(path, mesh, options);
  io::detail::AtomicFile file(path, {.force = options.force});
  const std::size_t total_lines = mesh.vertices.size() + mesh.vertex_normals.size() +
                                  mesh.triangle_uvs.size() + mesh.triangles.size() + 1;
  ChunkedText out(file, progress, total_lines);
  out.text() += "# cloudforge\n";
  out.text() += "# " + std::to_string(mesh.vertices.size()) + " vertices, " +
                std::to_string(mesh.triangles.size()) + " triangles\n";
  if (material.mtl) out.text() += "mtllib " + material.mtl_name + "\n";
  write_vertices(mesh, options.origin, out);
  write_normals(mesh, out);
  write_uvs(mesh, out);
  if (material.mtl) out.text() += "usemtl " + std::string(options.material_name) + "\n";
  write_faces(mesh, out);
  out.flush();
  if (material.mtl) material.png->commit(), material.mtl->commit();
  file.commit();
  progress.update(1.0, "writing OBJ");
}

}  // namespace cloudforge
