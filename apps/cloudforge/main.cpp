// cloudforge: one subcommand per capability. Exit codes: 0 ok, 1 bad input or failure, 2 usage.
#include <cstdio>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "cli_context.hpp"
#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/pipeline/pipeline.hpp"
#include "signal_cleanup.hpp"

namespace {

// CLI11 answers an unknown command ("cloudforge nosuch", "cloudforge filter sor") with only "A
// subcommand is required"; this names the nearest commands instead, or lists them.
std::optional<std::string> unknown_command(const CLI::App& app, int argc, char** argv) {
  const CLI::App* level = &app;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--") return std::nullopt;
    if (!arg.empty() && arg[0] == '-') {
      if (arg == "--threads") ++i;  // the only global option with a value (it may follow a command)
      continue;
    }
    std::vector<std::string> names;
    for (const CLI::App* sub : level->get_subcommands([](const CLI::App*) { return true; })) {
      if (sub->check_name(arg)) {
        names.clear();
        level = sub;
        break;
      }
      names.push_back(sub->get_name());
    }
    if (names.empty()) {
      if (level->get_subcommands([](const CLI::App*) { return true; }).empty()) return std::nullopt;
      continue;  // `level` is the command just named; look at its own subcommands next
    }
    const std::string what = level == &app ? "command" : level->get_name() + " command";
    const std::string near = cloudforge::pipeline::nearest_name(arg, names);
    std::string list;
    for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
    return "unknown " + what + " '" + arg + "'" +
           (near.empty() ? "; the choices are: " + list : " (did you mean '" + near + "'?)");
  }
  return std::nullopt;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace cloudforge;
  CLI::App app{"cloudforge: turn raw 3D captures into finished 3D models"};
  app.set_version_flag("--version", "cloudforge 0.1.0");
  app.require_subcommand(1);
  app.fallthrough();  // global flags may follow the subcommand
  cli::GlobalOptions global;
  app.add_option("--threads", global.threads, "Worker threads (0 = all hardware threads)")
      ->default_val(0)
      ->check(CLI::Range(0, 1024));
  app.add_flag("-q,--quiet", global.quiet, "No progress bars or notes on stderr");
  app.footer("Exit codes: 0 success, 1 bad input or failed operation, 2 usage error.");

  std::map<CLI::App*, cli::Runner> runners;
  auto add = [&](cli::Runner (*adder)(CLI::App&, const cli::GlobalOptions&)) {
    const std::size_t before = app.get_subcommands({}).size();
    cli::Runner runner = adder(app, global);
    runners[app.get_subcommands({})[before]] = std::move(runner);
  };
  add(cli::add_info_command);
  add(cli::add_convert_command);
  add(cli::add_sample_command);
  add(cli::add_run_command);
  add(cli::add_validate_command);
  add(cli::add_stages_command);
  add(cli::add_filter_command);
  add(cli::add_features_command);
  add(cli::add_normals_command);
  add(cli::add_view_command);
  add(cli::add_register_command);
  add(cli::add_merge_command);
  add(cli::add_mesh_command);
  add(cli::add_segment_command);
  add(cli::add_rgbd_command);
  add(cli::add_fuse_command);
  add(cli::add_compare_command);
  add(cli::add_sfm_command);
  add(cli::add_sfm_compare_command);
  add(cli::add_serve_command);
  add(cli::add_monitor_command);

  if (auto unknown = unknown_command(app, argc, argv)) {
    cli::print_error(*unknown);
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    // One line in the tool's own error format, then where the options are explained.
    cli::print_error(e.what());
    std::fprintf(stderr, "run with --help for the options\n");
    return 2;
  }
  set_thread_limit(global.threads);
  cli::install_signal_cleanup();  // no command leaves a temporary file behind on Ctrl-C
  try {
    for (CLI::App* sub : app.get_subcommands()) return runners.at(sub)();
  } catch (const pipeline::PipelineError& e) {
    for (const pipeline::Problem& problem : e.problems()) cli::print_error(problem.text());
    return e.usage() ? 2 : 1;
  } catch (const cli::UsageError& e) {
    cli::print_error(e.what());
    return 2;
  } catch (const Error& e) {
    cli::print_error(e.what());
    return 1;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "cloudforge: error: out of memory\n");
    return 1;
  } catch (const std::exception& e) {
    cli::print_error(e.what());
    return 1;
  }
  return 0;
}
