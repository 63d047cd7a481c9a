// Reader and writer stages for every file format.
#include <filesystem>

#include "cloudforge/core/error.hpp"
#include "cloudforge/io/io.hpp"
#include "cloudforge/pipeline/registry.hpp"

namespace cloudforge::pipeline {
namespace {

ParamSpec as_param(const std::string& def) {
  return choice_param("as", def, {"auto", "point_cloud", "mesh"},
                      "Read the file as a point cloud (vertices) or as a mesh; auto: a mesh for "
                      "OBJ and for a PLY that has faces, so faces are never dropped unasked");
}

PortTypes output_as(const ParamValues& p) {
  const std::string as = p.has("as") ? p.text("as") : "point_cloud";
  if (as != "auto") return as == "mesh" ? kMesh : kPointCloud;
  return holds_mesh(p.has("filename") ? p.text("filename") : "") ? kMesh : kPointCloud;
}

StageDefinition reader(std::string name, std::string what, std::vector<std::string> extensions,
                       bool meshes) {
  StageDefinition s;
  s.name = std::move(name);
  s.description = "Read " + what;
  s.kind = StageKind::Reader;
  s.extensions = std::move(extensions);
  s.params = {path_param("filename", "File to read")};
  s.output = meshes ? (kPointCloud | kMesh) : kPointCloud;
  if (meshes) {
    s.params.push_back(as_param(s.name == "readers.obj" ? "mesh" : "auto"));
    s.output_for = output_as;
  } else {
    s.output_for = [](const ParamValues&) { return PortTypes{kPointCloud}; };
  }
  s.run = [](const std::vector<Data>&, const ParamValues& p, StageContext& ctx) {
    const std::string file = p.text("filename");
    if (output_as(p) == kMesh)
      return Data::of(read_mesh(file, nullptr, {.progress = ctx.progress}));
    return Data::of(read_point_cloud(file, nullptr, {.progress = ctx.progress}));
  };
  return s;
}

// The encoding a choice names; nullopt for "auto" (the format's default: binary, text for
// OBJ/XYZ). A choice the format cannot store fails in the writer, naming `encoding`.
std::optional<Encoding> encoding_named(const std::string& name) {
  for (Encoding e :
       {Encoding::Ascii, Encoding::Binary, Encoding::BinaryBigEndian, Encoding::Compressed}) {
    if (encoding_name(e) == name) return e;
  }
  return std::nullopt;
}

void write_data(const Data& d, const std::string& file, std::optional<Encoding> encoding,
                bool force, StageContext& ctx) {
  WriteOptions w{encoding, ctx.progress};
  w.force = force;
  w.notes = ctx.warn;  // what the format cannot store is a stage warning, never dropped silently
  if (d.mesh)
    write_mesh(file, *d.mesh, w);
  else
    write_point_cloud(file, *d.cloud, w);
}

// `takes`: what the format can hold; a mesh into a points-only format is refused at validation
// (mesh.to_points says so explicitly) instead of losing its faces silently.
StageDefinition writer(std::string name, std::string what, std::vector<std::string> extensions,
                       std::vector<std::string> encodings, PortTypes takes) {
  StageDefinition s;
  s.name = std::move(name);
  s.description = "Write " + what + " (atomically: a failed write never leaves a partial file)";
  s.kind = StageKind::Writer;
  s.extensions = std::move(extensions);
  s.inputs = {{"in", takes, false}};
  s.output = takes;
  s.output_for = nullptr;
  s.params = {
      path_param("filename", "File to write (its folder must exist; run --mkdir creates it)")};
  if (!encodings.empty()) {
    // "auto" where offered, else binary (the second choice) for PCD and PLY.
    const std::string def =
        encodings[0] == "auto" || encodings.size() == 1 ? encodings[0] : encodings[1];
    s.params.push_back(choice_param("encoding", def, encodings, "How the data section is stored"));
  }
  s.params.push_back(bool_param("force", false, "Replace a read-only target file"));
  s.run = [](const std::vector<Data>& in, const ParamValues& p, StageContext& ctx) {
    const std::string file = p.text("filename");
    // Folders are never created here: a typo must not make one (check_files() / run --mkdir).
    const std::filesystem::path parent = std::filesystem::path(file).parent_path();
    std::error_code ec;
    if (!parent.empty() && !std::filesystem::is_directory(parent, ec)) {
      throw IoError(file, "the folder '" + parent.string() + "' does not exist (run with --mkdir)");
    }
    std::optional<Encoding> e;  // unset ("auto"): the format's default
    if (p.has("encoding")) e = encoding_named(p.text("encoding"));
    write_data(in.at(0), file, e, p.flag("force"), ctx);
    return in.at(0);  // writers pass their input through, so a pipeline can go on after them
  };
  return s;
}

}  // namespace

void register_io_stages(StageRegistry& r) {
  r.add(reader("readers.pcd", "a PCD file (ascii, binary, binary_compressed)", {".pcd"}, false));
  r.add(reader("readers.ply", "a PLY file (ascii or binary) as a cloud or a mesh", {".ply"}, true));
  r.add(reader("readers.obj", "a Wavefront OBJ mesh (or its vertices)", {".obj"}, true));
  r.add(reader("readers.xyz", "a text point file (.xyz .txt .csv .pts)",
               {".xyz", ".xyzn", ".xyzrgb", ".txt", ".csv", ".pts"}, false));
  r.add(reader("readers.auto", "any supported file, the format chosen by extension and magic", {},
               true));
  r.add(writer("writers.pcd", "a PCD file", {".pcd"}, {"ascii", "binary", "binary_compressed"},
               kPointCloud));
  r.add(writer("writers.ply", "a PLY file (cloud or mesh)", {".ply"},
               {"ascii", "binary", "binary_big_endian"}, kPointCloud | kMesh));
  r.add(writer("writers.obj", "a Wavefront OBJ mesh", {".obj"}, {}, kPointCloud | kMesh));
  r.add(writer("writers.xyz", "a text point file",
               {".xyz", ".xyzn", ".xyzrgb", ".txt", ".csv", ".pts"}, {}, kPointCloud));
  r.add(writer("writers.auto", "any supported file, the format chosen by extension", {},
               {"auto", "ascii", "binary", "binary_compressed", "binary_big_endian"},
               kPointCloud | kMesh));
}

}  // namespace cloudforge::pipeline
