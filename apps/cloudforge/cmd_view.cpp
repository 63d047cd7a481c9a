// `cloudforge view`: files shown in the browser front end served by the tool itself.
#include <cstdio>
#include <string>
#include <vector>

#include "cli_context.hpp"
#include "cloudforge/io/format.hpp"
#include "viewer_session.hpp"

namespace cloudforge::cli {

Runner add_view_command(CLI::App& app, const GlobalOptions&) {
  struct Options {
    std::vector<std::string> files;
    ServeCliOptions serve;
  };
  auto o = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "view", "Show clouds and meshes in the browser (one layer per file); prints the URL");
  sub->add_option("files", o->files, "Files to show (PCD, PLY, OBJ, XYZ)")->required();
  add_serve_options(sub, o->serve);
  add_color_option(sub, o->serve);
  add_face_budget_option(sub, o->serve);
  return [o]() {
    auto layers = std::make_shared<viewer::LayerStore>(o->serve.point_budget, o->serve.face_budget);
    // Every file is read (and big ones get their LOD tree) before the URL is printed, so a bad
    // file or --color field is one error line and exit 1, never a broken page.
    std::vector<std::shared_ptr<const viewer::LoadedLayer>> loaded;
    for (const std::string& f : o->files) {
      detect_format(f);
      loaded.push_back(layers->get(layers->add(f)));
      for (const std::string& note : loaded.back()->notes) {
        std::fprintf(stderr, "cloudforge: note: %s\n", note.c_str());
      }
    }
    viewer::ServerOptions options = server_options(o->serve, "view");
    options.color_mode = color_mode_from_flag(o->serve.color, &loaded);
    viewer::ViewerServer server(options, layers);
    return serve_until_interrupted(server, "viewer");
  };
}

}  // namespace cloudforge::cli
