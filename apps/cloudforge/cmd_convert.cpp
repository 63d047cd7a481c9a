// `cloudforge convert IN OUT`: between PCD, PLY, OBJ and XYZ, keeping every attribute the target
// format can hold (and telling what it cannot).
#include <algorithm>

#include "cli_context.hpp"
#include "cloudforge/core/error.hpp"
#include "cloudforge/io/io.hpp"
#include "write_flags.hpp"

namespace cloudforge::cli {
namespace {

struct ConvertOptions {
  std::string input, output;
  WriteFlags write;
};

}  // namespace

Runner add_convert_command(CLI::App& app, const GlobalOptions& global) {
  auto o = std::make_shared<ConvertOptions>();
  CLI::App* sub = app.add_subcommand(
      "convert", "Convert between .pcd .ply .obj .xyz (format from the extensions)");
  sub->add_option("input", o->input, "File to read")->required();
  sub->add_option("output", o->output, "File to write (replaced atomically)")->required();
  add_write_flags(sub, o->write);
  return [o, &global]() {
    // Checked before reading: a bad flag for the output format fails at once.
    WriteOptions w = write_options(o->write, o->output, global);
    (void)detect_format(o->input);  // a missing, non-regular or unknown input fails here
    ProgressBar read_bar("reading " + o->input, global.quiet);
    // A PLY without faces is a cloud: read as one, it keeps its global shift and attributes.
    if (holds_mesh(o->input)) {
      TriangleMesh mesh = read_mesh(o->input, nullptr, {.progress = read_bar.progress()});
      float largest = 0.0f;
      for (const Eigen::Vector3f& v : mesh.vertices) {
        if (v.allFinite()) largest = std::max(largest, v.cwiseAbs().maxCoeff());
      }
      if (largest > 1e5f) {
        note(global, "note: " + o->input +
                         ": mesh vertices keep float32 coordinates (meshes have "
                         "no global shift yet): beyond 100 km from 0 they lose millimetres");
      }
      ProgressBar bar("writing " + o->output, global.quiet);
      w.progress = bar.progress();
      write_mesh(o->output, mesh, w);
    } else {
      PointCloud cloud = read_point_cloud(o->input, nullptr, {.progress = read_bar.progress()});
      ProgressBar bar("writing " + o->output, global.quiet);
      w.progress = bar.progress();
      write_point_cloud(o->output, cloud, w);
    }
    return 0;
  };
}

}  // namespace cloudforge::cli
