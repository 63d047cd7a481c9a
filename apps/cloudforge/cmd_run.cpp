// `cloudforge run`, `cloudforge validate`: pipelines from JSON files.
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <fstream>

#include "byte_size.hpp"
#include "cli_context.hpp"
#include "cloudforge/core/error.hpp"
#include "cloudforge/core/printable.hpp"
#include "cloudforge/io/temporary_files.hpp"
#include "cloudforge/pipeline/events.hpp"
#include "cloudforge/pipeline/executor.hpp"
#include "cloudforge/viewer/monitor_feed.hpp"
#include "run_terminal.hpp"
#include "signal_cleanup.hpp"
#include "viewer_session.hpp"

namespace cloudforge::cli {
namespace {

using nlohmann::json;
using namespace cloudforge::pipeline;
namespace field = events::field;

std::atomic<bool> g_interrupted{false};
std::atomic<int> g_signal{SIGINT};

extern "C" void on_interrupt(int sig) {
  // The first Ctrl-C stops cleanly (atomic writes finish or vanish); a second one leaves at once,
  // taking the temporary files of the writes in progress with it.
  if (g_interrupted.exchange(true)) {
    remove_temporary_files();
    ::_exit(128 + sig);
  }
  g_signal = sig;
}

struct RunCliOptions {
  std::string pipeline;
  std::vector<std::string> set, vars;
  std::string input, output, events, workdir;
  bool keep_intermediate = false, resume = false, no_cache = false;
  std::string cache_budget = "2GiB";
  std::string progress = "auto";
  std::size_t jobs = 2;
  bool monitor = false;
  bool mkdir = false;
  ServeCliOptions serve;
};

std::pair<std::string, std::string> split_assignment(const std::string& text, const char* flag) {
  const std::size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw UsageError(std::string(flag) + ": expected NAME=VALUE, got '" + text + "'");
  }
  return {text.substr(0, eq), text.substr(eq + 1)};
}

PipelineOverrides overrides_from(const RunCliOptions& o) {
  PipelineOverrides ov;
  for (const auto& s : o.set) ov.set.push_back(split_assignment(s, "--set"));
  for (const auto& v : o.vars) {
    auto [name, value] = split_assignment(v, "--var");
    // "${out}/model.ply" with out empty is "/model.ply": a file in the root, never meant.
    if (value.empty()) throw UsageError("--var " + v + ": the value is empty (give a folder: .)");
    // A repeated variable is a mistake (which one was meant?), never silently the first or last.
    if (auto [it, fresh] = ov.variables.emplace(name, value); !fresh) {
      throw UsageError("--var " + v + ": " + name + " is already set to '" + it->second +
                       "' by an earlier --var (give each variable once)");
    }
  }
  if (!o.input.empty()) ov.input = o.input;
  if (!o.output.empty()) ov.output = o.output;
  return ov;
}

void add_pipeline_options(CLI::App* sub, RunCliOptions& o) {
  sub->add_option("pipeline", o.pipeline, "Pipeline JSON file")->required();
  sub->add_option("--set", o.set, "Override a parameter: STAGE.PARAM=VALUE (STAGE: tag or type)");
  sub->add_option("--var", o.vars, "Replace ${NAME} in the pipeline's strings: NAME=VALUE");
  sub->add_option("--input", o.input, "Filename of the pipeline's only reader");
  sub->add_option("--output", o.output, "Filename of the pipeline's only writer");
  sub->add_flag("--mkdir", o.mkdir, "Create writers' missing folders (refused otherwise)");
}

std::string describe_output(const json& s) {
  if (s.is_null()) return "";
  if (s["type"] == "mesh") {
    return std::to_string(s["vertices"].get<std::size_t>()) + " vertices, " +
           std::to_string(s["triangles"].get<std::size_t>()) + " triangles";
  }
  std::string text = std::to_string(s["points"].get<std::size_t>()) + " points";
  if (s.contains("organized")) {
    text += " (" + std::to_string(s["organized"][0].get<unsigned>()) + "x" +
            std::to_string(s["organized"][1].get<unsigned>()) + ")";
  }
  return text;
}

// `run` is null without a run folder.
void print_table(const RunReport& report, const RunOptions* run) {
  std::printf("%-24s %-28s %-9s %9s %9s %9s  %s\n", "stage", "type", "status", "wall s", "cpu s",
              "rss MB", "output");
  for (const StageReport& s : report.stages) {
    std::printf("%-24s %-28s %-9s %9.3f %9.3f %9.1f  %s\n", s.tag.c_str(), s.type.c_str(),
                stage_status_name(s.status), s.wall_seconds, s.cpu_seconds, s.peak_rss_mb,
                describe_output(s.summary).c_str());
  }
  std::printf("total %.3f s\n", report.wall_seconds);
  if (run == nullptr) return;
  const CacheReport& c = report.cache;
  std::printf("reused %zu stage%s, ran %zu; the run folder keeps %zu result%s, %s", c.reused,
              c.reused == 1 ? "" : "s", c.ran, c.results, c.results == 1 ? "" : "s",
              byte_size_text(c.bytes).c_str());
  if (run->keep_intermediate)
    std::printf(" (--keep-intermediate: no budget)\n");
  else
    std::printf(" (budget %s%s)\n", byte_size_text(run->cache_budget_bytes).c_str(),
                c.evicted ? (", " + std::to_string(c.evicted) + " older evicted").c_str() : "");
}

}  // namespace

Runner add_run_command(CLI::App& app, const GlobalOptions& global) {
  auto o = std::make_shared<RunCliOptions>();
  CLI::App* sub =
      app.add_subcommand("run", "Run a pipeline (JSON): validate it, then run its stages");
  add_pipeline_options(sub, *o);
  sub->add_option("--events", o->events, "Write run events as JSON lines to this file");
  sub->add_option("--workdir", o->workdir,
                  "Run folder: previews, events.jsonl and saved stage results; a run again in "
                  "the same folder reuses the results of unchanged stages");
  auto* budget = sub->add_option("--cache-budget", o->cache_budget,
                                 "Results of earlier runs kept in WORKDIR (e.g. 500MiB, 2GiB; "
                                 "least recently used removed first)")
                     ->capture_default_str()
                     ->check(CLI::Validator(
                         [](std::string& text) {
                           try {
                             parse_byte_size(text, "--cache-budget");
                             return std::string();
                           } catch (const Error& e) {
                             const std::string what = e.what();  // CLI11 names the option itself
                             const std::size_t colon = what.find(": ");
                             return colon == std::string::npos ? what : what.substr(colon + 2);
                           }
                         },
                         "SIZE"));
  auto* keep = sub->add_flag("--keep-intermediate", o->keep_intermediate,
                             "Keep every stage result in WORKDIR: no --cache-budget");
  keep->excludes(budget);
  auto* no_cache =
      sub->add_flag("--no-cache", o->no_cache,
                    "Recompute every stage, reusing nothing (results are still saved)");
  sub->add_flag("--resume", o->resume,
                "Reuse the results of unchanged stages (the default with --workdir; kept for "
                "old scripts)")
      ->excludes(no_cache);
  sub->add_option("--progress", o->progress,
                  "Progress bars on stderr: auto (when it is a terminal), always, never "
                  "(-q: never)")
      ->capture_default_str()
      ->check(CLI::IsMember({"auto", "always", "never"}));
  sub->add_option("--jobs", o->jobs, "Stages run at the same time")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  sub->add_flag("--monitor", o->monitor,
                "Serve a live monitor page (stage graph, progress, previews); keeps serving "
                "after the run until Ctrl-C");
  add_serve_options(sub, o->serve);
  return [o, &global]() {
    if ((o->resume || o->keep_intermediate || o->no_cache) && o->workdir.empty()) {
      throw InvalidArgument("--resume/--no-cache/--keep-intermediate", "need --workdir");
    }
    const std::uint64_t budget_bytes = parse_byte_size(o->cache_budget, "--cache-budget");
    const Pipeline pipeline =
        load_pipeline(o->pipeline, StageRegistry::builtin(), overrides_from(*o));
    std::shared_ptr<void> remove_temporary;  // declared before the monitor: removed after it stops
    if (o->monitor && o->workdir.empty()) {
      // Previews need a run folder; a monitored run without one gets a temporary folder, removed
      // at exit (give --workdir to keep one).
      o->workdir = (std::filesystem::temp_directory_path() /
                    ("cloudforge-run-" + std::to_string(::getpid())))
                       .string();
      remove_temporary = std::shared_ptr<void>(nullptr, [dir = o->workdir](void*) {
        std::error_code ec;
        std::filesystem::remove_all(dir, ec);
      });
    }
    RunOptions run;
    run.workdir = o->workdir;
    run.keep_intermediate = o->keep_intermediate;
    run.reuse = !o->no_cache;
    run.cache_budget_bytes = budget_bytes;
    run.jobs = o->jobs;
    run.cancel = &g_interrupted;
    std::vector<std::unique_ptr<std::ofstream>> logs;
    auto log_to = [&](const std::string& path) {
      logs.push_back(std::make_unique<std::ofstream>(path, std::ios::trunc));
      if (!*logs.back()) throw IoError(path, "cannot write the event log");
      std::ofstream* out = logs.back().get();
      run.sinks.push_back([out](const json& e) { *out << e.dump() << '\n' << std::flush; });
    };
    FileChecks files{.missing_folders = o->mkdir ? MissingFolders::Create : MissingFolders::Refuse};
    const std::string workdir_log = (std::filesystem::path(o->workdir) / "events.jsonl").string();
    if (!o->workdir.empty()) files.logs.emplace_back("--workdir", workdir_log);
    if (!o->events.empty()) files.logs.emplace_back("--events", o->events);
    // The run folder first: the README's main job puts the outputs' folder around it.
    if (!o->workdir.empty()) std::filesystem::create_directories(o->workdir);
    check_files(pipeline, files);
    if (!o->workdir.empty()) {
      std::error_code
          ec;  // the run folder's own log: a link planted there is removed, not followed
      std::filesystem::remove(workdir_log, ec);
      log_to(workdir_log);
    }
    if (!o->events.empty()) log_to(o->events);
    auto view =
        std::make_shared<RunTerminal>(global.quiet, o->progress == "always"  ? ProgressMode::Always
                                                    : o->progress == "never" ? ProgressMode::Never
                                                                             : ProgressMode::Auto);
    run.sinks.push_back([view](const json& e) { (*view)(e); });
    std::unique_ptr<viewer::ViewerServer> monitor;
    std::shared_ptr<viewer::MonitorFeed> feed;
    if (o->monitor) {
      auto layers = std::make_shared<viewer::LayerStore>(o->serve.point_budget);
      auto log = std::make_shared<viewer::EventLog>();
      feed = std::make_shared<viewer::MonitorFeed>(o->workdir, layers, log);
      run.sinks.push_back([feed](const json& e) { feed->record(e); });
      monitor =
          std::make_unique<viewer::ViewerServer>(server_options(o->serve, "monitor"), layers, log);
      start_and_announce(*monitor, "monitor");
    }

    std::signal(SIGINT, on_interrupt);
    std::signal(SIGTERM, on_interrupt);
    const RunReport report = run_pipeline(pipeline, run);
    install_signal_cleanup();  // back to the handlers every command has
    view->clear();
    if (!global.quiet) print_table(report, o->workdir.empty() ? nullptr : &run);
    if (monitor && !report.cancelled) {
      std::printf("cloudforge: run finished; the monitor stays at %s (Ctrl-C to stop)\n",
                  monitor->url().c_str());
      std::fflush(stdout);
      wait_for_interrupt();
      monitor->stop();
    }
    if (report.cancelled) {
      std::fprintf(stderr, "cloudforge: interrupted; finished outputs are kept%s\n",
                   o->workdir.empty() ? "" : " (run it again with this --workdir to go on)");
      return 128 + g_signal.load();  // 130 for SIGINT, 143 for SIGTERM
    }
    if (!report.ok) {
      print_error(report.error);
      return 1;
    }
    if (!global.quiet && !o->workdir.empty()) {
      std::printf("run folder: %s (events.jsonl, previews/)\n", o->workdir.c_str());
    }
    return 0;
  };
}

Runner add_validate_command(CLI::App& app, const GlobalOptions& global) {
  auto o = std::make_shared<RunCliOptions>();
  CLI::App* sub = app.add_subcommand("validate", "Check a pipeline without running it");
  add_pipeline_options(sub, *o);
  return [o, &global]() {
    const Pipeline p = load_pipeline(o->pipeline, StageRegistry::builtin(), overrides_from(*o));
    check_files(p, {.missing_folders = o->mkdir ? MissingFolders::Allow : MissingFolders::Refuse});
    for (const Problem& w : p.warnings)
      std::fprintf(stderr, "cloudforge: warning: %s\n", printable(w.text()).c_str());
    if (!global.quiet) {
      std::printf("%s: valid, %zu stages\n", o->pipeline.c_str(), p.nodes.size());
      for (std::size_t i : p.order) {
        const StageNode& n = p.nodes[i];
        std::string inputs;
        for (std::size_t j : n.inputs) inputs += (inputs.empty() ? " <- " : ", ") + p.nodes[j].tag;
        std::printf("  %-24s %s%s\n", n.tag.c_str(), n.definition->name.c_str(), inputs.c_str());
      }
    }
    return 0;
  };
}

}  // namespace cloudforge::cli
