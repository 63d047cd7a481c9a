// Reader and writer stages for every file format.
#include <filesystem>

#include "cloudforge/core/error.hpp"
#include "cloudforge/io/io.hpp"
#include "cloudforge/io/split_write.hpp"
#include "cloudforge/pipeline/registry.hpp"
#include "pipeline/stage_helpers.hpp"

namespace cloudforge::pipeline {
namespace {

// What a reader makes of its file.
enum class ReadAs { Auto, PointCloud, Mesh };
constexpr NamedValue<ReadAs> kReadAsNames[] = {
    {ReadAs::Auto, "auto"}, {ReadAs::PointCloud, "point_cloud"}, {ReadAs::Mesh, "mesh"}};

struct ReaderStageOptions {
  std::string filename;
  ReadAs as = ReadAs::PointCloud;  // readers of points-only formats have no `as` parameter
};

PortTypes output_as(const ReaderStageOptions& o) {
  if (o.as != ReadAs::Auto) return o.as == ReadAs::Mesh ? kMesh : kPointCloud;
  return holds_mesh(o.filename) ? kMesh : kPointCloud;
}

StageDefinition reader(std::string name, std::string what, std::vector<std::string> extensions,
                       bool meshes) {
  const ReadAs def = name == "readers.obj" ? ReadAs::Mesh : ReadAs::Auto;
  StageParams<ReaderStageOptions> p(ReaderStageOptions{.as = meshes ? def : ReadAs::PointCloud});
  p.add_path("filename", &ReaderStageOptions::filename, "File to read");
  if (meshes) {
    p.add("as", &ReaderStageOptions::as, kReadAsNames,
          "Read the file as a point cloud (vertices) or as a mesh; auto: a mesh for OBJ and for a "
          "PLY that has faces, so faces are never dropped unasked");
  }
  StageDefinition s = detail::bound_stage(
      std::move(name), "Read " + what, p,
      [](const std::vector<Data>&, const ReaderStageOptions& o, StageContext& ctx) {
        if (output_as(o) == kMesh)
          return Data::of(read_mesh(o.filename, nullptr, {.progress = ctx.progress}));
        return Data::of(read_point_cloud(o.filename, nullptr, {.progress = ctx.progress}));
      });
  s.kind = StageKind::Reader;
  s.extensions = std::move(extensions);
  s.output = meshes ? (kPointCloud | kMesh) : kPointCloud;
  // Validation asks before the file is read: the filled options say what it will give.
  s.output_for = [p](const ParamValues& v) { return output_as(p.fill(v.json())); };
  return s;
}

// An encoding choice; "auto" (nullopt) is the format's default: binary, text for OBJ/XYZ.
using EncodingChoice = NamedValue<std::optional<Encoding>>;

// The choices of a writer offering `encodings` (and "auto" first when `with_auto`).
std::span<const EncodingChoice> encoding_choices(std::vector<Encoding> encodings, bool with_auto) {
  // One table per writer, alive as long as the registry (built once).
  static std::vector<std::unique_ptr<std::vector<EncodingChoice>>> tables;
  auto table = std::make_unique<std::vector<EncodingChoice>>();
  if (with_auto) table->push_back({std::nullopt, "auto"});
  for (Encoding e : encodings) table->push_back({e, encoding_name(e)});
  tables.push_back(std::move(table));
  return *tables.back();
}

struct WriterStageOptions {
  std::string filename;
  std::optional<Encoding> encoding;  // nullopt: the format's default
  bool force = false;
  std::string split_field;  // non-empty: one file per label of this field, nothing at filename
};

void write_data(const Data& d, const WriterStageOptions& o, StageContext& ctx) {
  WriteOptions w{o.encoding, ctx.progress};
  w.force = o.force;
  w.notes = ctx.warn;  // what the format cannot store is a stage warning, never dropped silently
  if (!o.split_field.empty()) {
    if (d.mesh) throw InvalidArgument("split_field", "splits point clouds, not meshes");
    const SplitWriteResult r = write_point_cloud_split(o.filename, *d.cloud, o.split_field, w);
    ctx.progress.update(1, std::to_string(r.files.size()) + " files, " +
                               (r.files.empty() ? "no label >= 0" : r.files.front() + " first"));
    if (r.files.empty()) detail::warn(ctx, "split_field " + o.split_field + ": no label >= 0");
    if (!r.stale.empty()) {
      detail::warn(ctx, std::to_string(r.stale.size()) +
                            " files from an earlier split remain beside them (not written now, "
                            "not deleted): " +
                            r.stale.front() + (r.stale.size() > 1 ? ", ..." : ""));
    }
  } else if (d.mesh) {
    w.texture = d.texture.get();
    write_mesh(o.filename, *d.mesh, w);
  } else
    write_point_cloud(o.filename, *d.cloud, w);
}

// `takes`: what the format can hold; a mesh into a points-only format is refused at validation
// (mesh.to_points says so explicitly) instead of losing its faces silently. `encodings`: what it
// can store, in the order listed (none: text only); `with_auto` offers "auto" and defaults to it.
StageDefinition writer(std::string name, std::string what, std::vector<std::string> extensions,
                       std::vector<Encoding> encodings, bool with_auto, PortTypes takes) {
  WriterStageOptions defaults;  // "auto" where offered, else binary
  if (!encodings.empty() && !with_auto) defaults.encoding = Encoding::Binary;
  StageParams<WriterStageOptions> p(defaults);
  p.add_path("filename", &WriterStageOptions::filename,
             "File to write (its folder must exist; run --mkdir creates it)");
  if (!encodings.empty()) {
    p.add("encoding", &WriterStageOptions::encoding, encoding_choices(encodings, with_auto),
          "How the data section is stored");
  }
  p.add("force", &WriterStageOptions::force, "", "Replace a read-only target file");
  if (takes & kPointCloud) {
    p.add("split_field", &WriterStageOptions::split_field, "",
          "An integer field (cluster_id): one file per label >= 0, named like filename with "
          "_LABEL before the extension, instead of filename itself");
  }
  StageDefinition s = detail::bound_stage(
      std::move(name),
      "Write " + what + " (atomically: a failed write never leaves a partial file)", p,
      [](const std::vector<Data>& in, const WriterStageOptions& o, StageContext& ctx) {
        // Folders are never created here: a typo must not make one (check_files / run --mkdir).
        const std::filesystem::path parent = std::filesystem::path(o.filename).parent_path();
        std::error_code ec;
        if (!parent.empty() && !std::filesystem::is_directory(parent, ec)) {
          throw IoError(o.filename,
                        "the folder '" + parent.string() + "' does not exist (run with --mkdir)");
        }
        write_data(in.at(0), o, ctx);
        return in.at(0);  // writers pass their input through, so a pipeline can go on after them
      });
  s.kind = StageKind::Writer;
  s.extensions = std::move(extensions);
  s.inputs = {{"in", takes, false}};
  s.output = takes;
  return s;
}

}  // namespace

void register_io_stages(StageRegistry& r) {
  using enum Encoding;
  r.add(reader("readers.pcd", "a PCD file (ascii, binary, binary_compressed)", {".pcd"}, false));
  r.add(reader("readers.ply", "a PLY file (ascii or binary) as a cloud or a mesh", {".ply"}, true));
  r.add(reader("readers.obj", "a Wavefront OBJ mesh (or its vertices)", {".obj"}, true));
  r.add(reader("readers.xyz", "a text point file (.xyz .txt .csv .pts)",
               {".xyz", ".xyzn", ".xyzrgb", ".txt", ".csv", ".pts"}, false));
  r.add(reader("readers.gltf", "a glTF 2.0 file (.gltf JSON or .glb binary) as a mesh or a cloud",
               {".gltf", ".glb"}, true));
  r.add(reader("readers.auto", "any supported file, the format chosen by extension and magic", {},
               true));
  r.add(writer("writers.pcd", "a PCD file", {".pcd"}, {Ascii, Binary, Compressed}, false,
               kPointCloud));
  r.add(writer("writers.ply", "a PLY file (cloud or mesh)", {".ply"},
               {Ascii, Binary, BinaryBigEndian}, false, kPointCloud | kMesh));
  r.add(writer("writers.obj", "a Wavefront OBJ mesh", {".obj"}, {}, false, kPointCloud | kMesh));
  r.add(writer("writers.xyz", "a text point file",
               {".xyz", ".xyzn", ".xyzrgb", ".txt", ".csv", ".pts"}, {}, false, kPointCloud));
  r.add(writer("writers.gltf", "a glTF 2.0 file: .glb binary or .gltf JSON with the buffer inside",
               {".glb", ".gltf"}, {}, false, kPointCloud | kMesh));
  r.add(writer("writers.auto", "any supported file, the format chosen by extension", {},
               {Ascii, Binary, Compressed, BinaryBigEndian}, true, kPointCloud | kMesh));
}

}  // namespace cloudforge::pipeline
