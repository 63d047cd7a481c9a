// `cloudforge convert IN OUT`: between PCD, PLY, OBJ and XYZ, keeping every attribute the target
// format can hold.
#include "cli_context.hpp"
#include "cloudforge/core/error.hpp"
#include "cloudforge/io/io.hpp"

namespace cloudforge::cli {
namespace {

struct ConvertOptions {
  std::string input, output;
  bool ascii = false, binary = false, compressed = false, big_endian = false;
};

bool holds_meshes(FileFormat f) { return f == FileFormat::Ply || f == FileFormat::Obj; }

}  // namespace

Runner add_convert_command(CLI::App& app, const GlobalOptions& global) {
  auto o = std::make_shared<ConvertOptions>();
  CLI::App* sub = app.add_subcommand(
      "convert", "Convert between .pcd .ply .obj .xyz (format from the extensions)");
  sub->add_option("input", o->input, "File to read")->required();
  sub->add_option("output", o->output, "File to write (replaced atomically)")->required();
  auto* ascii = sub->add_flag("--ascii", o->ascii, "Text data (PCD ascii, PLY ascii)");
  auto* binary = sub->add_flag("--binary", o->binary, "Binary data (the default; PLY little endian)");
  auto* compressed =
      sub->add_flag("--compressed", o->compressed, "PCD binary_compressed (LZF)");
  auto* big = sub->add_flag("--big-endian", o->big_endian, "PLY binary_big_endian");
  ascii->excludes(binary)->excludes(compressed)->excludes(big);
  binary->excludes(compressed)->excludes(big);
  compressed->excludes(big);
  return [o, &global]() {
    WriteOptions w;
    w.encoding = o->ascii        ? Encoding::Ascii
                 : o->compressed ? Encoding::Compressed
                 : o->big_endian ? Encoding::BinaryBigEndian
                                 : Encoding::Binary;
    const FileFormat in = detect_format(o->input);
    const FileFormat out = format_from_extension(o->output);
    ProgressBar read_bar("reading " + o->input, global.quiet);
    if (holds_meshes(in)) {
      TriangleMesh mesh = read_mesh(o->input, nullptr, read_bar.progress());
      if (!mesh.triangles.empty() && !holds_meshes(out)) {
        note(global, "note: " + o->output + " holds points only; " +
                         std::to_string(mesh.triangles.size()) + " triangles are not written");
      }
      ProgressBar bar("writing " + o->output, global.quiet);
      w.progress = bar.progress();
      write_mesh(o->output, mesh, w);
    } else {
      PointCloud cloud = read_point_cloud(o->input, nullptr, read_bar.progress());
      ProgressBar bar("writing " + o->output, global.quiet);
      w.progress = bar.progress();
      write_point_cloud(o->output, cloud, w);
    }
    return 0;
  };
}

}  // namespace cloudforge::cli
