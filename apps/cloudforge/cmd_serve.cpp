// `cloudforge serve`: a folder of results browsed in the viewer.
#include <filesystem>
#include <string>

#include "cli_context.hpp"
#include "cloudforge/core/error.hpp"
#include "viewer_session.hpp"

namespace cloudforge::cli {

namespace fs = std::filesystem;

Runner add_serve_command(CLI::App& app, const GlobalOptions&) {
  struct Options {
    std::string root;
    ServeCliOptions serve;
  };
  auto o = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "serve",
      "Serve a folder to the browser viewer and pipeline editor (only files under --root)");
  sub->add_option("--root", o->root, "Folder whose files may be listed and viewed")->required();
  add_serve_options(sub, o->serve);
  add_face_budget_option(sub, o->serve);
  add_color_option(sub, o->serve);
  return [o]() {
    if (!fs::is_directory(o->root)) throw Error("--root " + o->root + ": not a folder");
    viewer::ServerOptions options = server_options(o->serve, "serve");
    options.browse_root = fs::canonical(o->root);
    options.editor = true;  // the pipeline editor works in the same folder
    viewer::ViewerServer server(
        options, std::make_shared<viewer::LayerStore>(o->serve.point_budget, o->serve.face_budget));
    return serve_until_interrupted(server, "viewer of " + options.browse_root.string());
  };
}

}  // namespace cloudforge::cli
