// `cloudforge filter NAME IN OUT [--PARAM VALUE ...]`, `features NAME IN OUT ...`, `mesh METHOD
// IN OUT ...` and `segment METHOD IN OUT ... [--split DIR]`: one stage on one file. The
// subcommands and their options are generated from the stage registry, so every filters.* /
// features.* / surface.* / mesh.* / segmentation.* stage is here with the parameters, units and
// defaults it declares; `cloudforge normals IN OUT` is features.normals.
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <utility>

#include "cli_context.hpp"
#include "cloudforge/core/error.hpp"
#include "cloudforge/core/printable.hpp"
#include "cloudforge/pipeline/events.hpp"
#include "cloudforge/pipeline/executor.hpp"
#include "segment_split.hpp"
#include "write_flags.hpp"

namespace cloudforge::cli {
namespace {

using namespace cloudforge::pipeline;

struct FilterCall {
  const StageDefinition* stage = nullptr;
  CLI::App* app = nullptr;
  std::string input, output;
  std::map<std::string, std::string> values;  // parameter -> text given on the command line
  std::map<std::string, std::string> flags;   // bool parameter -> "true"/"false", "" when not given
  WriteFlags write;                           // --ascii/--binary/--compressed/--big-endian, --force
  std::string split_dir;                      // segment --split: one file per label there
  std::vector<std::string> more_inputs;       // files for the stage's ports after the first
};

// A stage of the family with a fixed list of inputs: the first is IN, the others are options
// named after their ports (segment polygonal_prism IN OUT --base table.pcd).
bool is_fixed_input(const StageDefinition& s, const std::string& prefix) {
  return s.kind == StageKind::Filter && s.name.rfind(prefix, 0) == 0 && !s.inputs.empty() &&
         std::none_of(s.inputs.begin(), s.inputs.end(),
                      [](const PortSpec& p) { return p.variadic; });
}

std::string option_help(const ParamSpec& p) {
  std::string help = p.description;
  if (!p.unit.empty()) help += " [" + p.unit + "]";
  help += "; " + p.expectation();
  if (!p.required) help += "; default " + p.default_value.dump();
  return help;
}

std::string dashed(std::string name) {
  std::replace(name.begin(), name.end(), '_', '-');
  return name;
}

// The generated pipeline (a reader per input, the stage, writers) in this command's words:
// "--voxel-size abc" for an option the user typed, "input", "--base", "--split" or "output" for
// the files (`words`, per node; the stage is node `at`), never "pipeline[2].filename" on a
// command line that never mentioned a pipeline.
Problem in_command_terms(Problem p, const std::vector<std::string>& words, std::size_t at) {
  if (p.stage_index == at) {
    p.where =
        p.param.empty() ? "" : "--" + dashed(p.param) + (p.value.empty() ? "" : " " + p.value);
  } else if (p.stage_index < words.size()) {
    p.where = words[p.stage_index];
    if (p.stage_index > at && p.related_stage_index < at) {
      p.message = "'" + p.value + "' is also " +
                  (p.related_stage_index == 0 ? "the input"
                                              : "the " + words[p.related_stage_index] + " file") +
                  ": writing it would destroy the input";
    }
  }
  return p;
}

// The label field `--split` divides by: the one the stage adds, or segment_id where a fitting
// stage labels (`output` label); "" when the stage outputs a selection of points instead.
std::string split_field_of(const FilterCall& c) {
  if (!c.stage->adds_attributes.empty()) return c.stage->adds_attributes.front();
  for (const ParamSpec& p : c.stage->params) {
    if (p.name != "output") continue;
    const auto given = c.values.find("output");
    const std::string value =
        given != c.values.end() ? given->second : p.default_value.get<std::string>();
    return value == "label" ? "segment_id" : "";
  }
  return "";
}

void add_stage_options(FilterCall& c) {
  c.app->add_option("input", c.input, "File to read")->required();
  c.app->add_option("output", c.output, "File to write (format from the extension)")->required();
  add_write_flags(c.app, c.write);
  c.more_inputs.resize(c.stage->inputs.size() - 1);
  for (std::size_t i = 1; i < c.stage->inputs.size(); ++i) {
    const PortSpec& port = c.stage->inputs[i];
    c.app
        ->add_option("--" + dashed(port.name), c.more_inputs[i - 1],
                     "File read as the stage's " + port.name + " input")
        ->required();
  }
  for (const ParamSpec& p : c.stage->params) {
    std::string names = "--" + p.name;
    const std::string dash = dashed(p.name);
    if (dash != p.name) names += ",--" + dash;
    if (p.type == ParamType::Bool) {
      // Bare (--keep-organized), --keep-organized=false or --no-keep-organized.
      std::string flag_names = "--" + p.name + "{true}";
      if (dash != p.name) flag_names += ",--" + dash + "{true}";
      flag_names += ",!--no-" + dash;
      c.app->add_flag(flag_names, c.flags[p.name], option_help(p));
      continue;
    }
    std::string type = param_type_name(p.type);
    for (char& ch : type) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
    CLI::Option* option = c.app->add_option_function<std::string>(
        names, [&c, name = p.name](const std::string& v) { c.values[name] = v; }, option_help(p));
    option->type_name(type);
    if (p.required) option->required();  // a usage error naming the option, like a missing file
  }
}

// Runs the one stage of `c`: reader -> stage -> writer, validated like any pipeline.
int run_call(FilterCall& c, const GlobalOptions& global) {
  PipelineOverrides o;
  for (const auto& [name, value] : c.values) o.set.emplace_back(c.stage->name + "." + name, value);
  for (const auto& [name, value] : c.flags) {
    if (!value.empty()) o.set.emplace_back(c.stage->name + "." + name, value);
  }
  // An encoding flag the output format lacks fails here, naming the flag, before any reading.
  const WriteOptions w = write_options(c.write, c.output, global);
  nlohmann::json writer{
      {"type", "writers.auto"}, {"tag", "output"}, {"filename", c.output}, {"force", w.force}};
  if (w.encoding) writer["encoding"] = std::string(encoding_name(*w.encoding));
  nlohmann::json text = nlohmann::json::array(
      {nlohmann::json{{"type", "readers.auto"}, {"tag", "input"}, {"filename", c.input}}});
  std::vector<std::string> words = {"input"}, files = {c.input};
  nlohmann::json inputs = nlohmann::json::array({"input"});
  for (std::size_t i = 0; i < c.more_inputs.size(); ++i) {
    const std::string tag = c.stage->inputs[i + 1].name;
    text.push_back({{"type", "readers.auto"}, {"tag", tag}, {"filename", c.more_inputs[i]}});
    inputs.push_back(tag);
    words.push_back("--" + dashed(tag));
    files.push_back(c.more_inputs[i]);
  }
  const std::size_t at = words.size();
  text.push_back({{"type", c.stage->name}, {"inputs", inputs}});
  words.push_back("");
  if (!c.split_dir.empty()) {
    check_split_folder(c.split_dir);
    const std::string field = split_field_of(c);
    if (field.empty()) {
      throw UsageError("--split: " + c.stage->name +
                       " labels no segments with these options (its output is a selection of "
                       "points; --output label labels them)");
    }
    // Before OUT's writer: a split that fails leaves neither the parts nor OUT.
    nlohmann::json split = writer;
    split["tag"] = "split";
    split["filename"] =
        (std::filesystem::path(c.split_dir) / std::filesystem::path(c.output).filename()).string();
    split["split_field"] = field;
    text.push_back(split);
    words.push_back("--split");
  }
  text.push_back(writer);
  words.push_back("output");
  Pipeline p;
  try {
    p = parse_pipeline(text.dump(), c.stage->name, StageRegistry::builtin(), o);
  } catch (const PipelineError& e) {
    std::vector<Problem> problems;
    for (Problem problem : e.problems()) {
      // On this command there is no pipeline to add mesh.to_points to: say what to do instead.
      if (!problem.hint.empty()) {
        problem.hint = problem.stage_index > at
                           ? "give the output a mesh format (.ply, .obj, .glb or .gltf)"
                           : "`cloudforge convert` " +
                                 files.at(std::min(problem.stage_index, at - 1)) +
                                 " to .pcd first to drop the faces";
      }
      problems.push_back(in_command_terms(std::move(problem), words, at));
    }
    throw PipelineError(problems, e.usage());
  }
  // Values the stage ignores (a viewpoint while the sensor pose is used), in this command's words.
  for (const Problem& ignored : p.warnings) {
    note(global, "note: " + printable(in_command_terms(ignored, words, at).text()));
  }
  p.warnings.clear();  // said here; the run would repeat them in the pipeline's words
  try {
    check_files(p);  // the output may not replace the input, and its folder must exist
  } catch (const PipelineError& e) {
    std::vector<Problem> problems;
    for (Problem problem : e.problems()) {
      if (!problem.hint.empty()) problem.hint = "create it first";  // this command has no --mkdir
      problems.push_back(in_command_terms(std::move(problem), words, at));
    }
    throw PipelineError(problems);
  }
  ProgressBar bar(c.stage->name, global.quiet);
  RunOptions run;
  Progress progress = bar.progress();
  auto split_said = std::make_shared<std::string>();  // the split writer's last word: its files
  run.sinks.push_back([progress, &global, split_said](const nlohmann::json& e) {
    if (events::is(e, events::kProgress) && e.value(events::field::kStage, "") == "split") {
      *split_said = e.value(events::field::kMessage, std::string());
    }
    if (events::is(e, events::kProgress) && progress.report) progress.report(e["fraction"], "");
    // What the output format cannot store (the writer's notes), as convert prints it.
    if (events::is(e, events::kWarning)) note(global, "note: " + e.value("message", std::string()));
  });
  const RunReport r = run_pipeline(p, run);
  if (!r.ok) throw Error(r.error);
  if (!global.quiet) {
    const auto& in = r.stages[0].summary;
    const auto& out = r.stages[at].summary;
    auto size = [](const nlohmann::json& s) {
      if (s.value("type", "") == "mesh") {
        return std::to_string(s.value("vertices", std::size_t{0})) + " vertices, " +
               std::to_string(s.value("triangles", std::size_t{0})) + " triangles";
      }
      return std::to_string(s.value("points", std::size_t{0})) + " points";
    };
    std::printf("%s: %s -> %s: %s -> %s (%.3f s)\n", c.stage->name.c_str(), c.input.c_str(),
                c.output.c_str(), size(in).c_str(), size(out).c_str(), r.stages[at].wall_seconds);
  }
  if (!c.split_dir.empty() && !global.quiet) std::printf("--split: %s\n", split_said->c_str());
  return 0;
}

Runner add_family(CLI::App& app, const GlobalOptions& global, const std::string& command,
                  const std::vector<std::string>& prefixes, const std::string& description,
                  bool split = false) {
  CLI::App* sub = app.add_subcommand(command, description);
  sub->require_subcommand(1);
  auto calls = std::make_shared<std::vector<FilterCall>>();
  std::vector<std::size_t> prefix_sizes;
  for (const std::string& prefix : prefixes) {
    for (const StageDefinition* s : StageRegistry::builtin().all()) {
      if (is_fixed_input(*s, prefix)) calls->push_back({s}), prefix_sizes.push_back(prefix.size());
    }
  }
  for (std::size_t i = 0; i < calls->size(); ++i) {
    FilterCall& c = (*calls)[i];
    const std::string name = c.stage->name.substr(prefix_sizes[i]);
    c.app = sub->add_subcommand(name, c.stage->description);
    if (dashed(name) != name) c.app->alias(dashed(name));  // options take dashes; so do names
    add_stage_options(c);
    if (split) {
      c.app->add_option("--split", c.split_dir,
                        "Also write each segment to its own file in this folder "
                        "(OUT's name with _LABEL)");
    }
  }
  return [calls, &global]() {
    for (FilterCall& c : *calls) {
      if (c.app->parsed()) return run_call(c, global);
    }
    return 2;
  };
}

}  // namespace

Runner add_filter_command(CLI::App& app, const GlobalOptions& global) {
  return add_family(app, global, "filter", {"filters."},
                    "Run one filter on a file: filter NAME IN OUT [--PARAM VALUE]");
}

Runner add_features_command(CLI::App& app, const GlobalOptions& global) {
  return add_family(app, global, "features", {"features."},
                    "Compute per-point features into a file: features NAME IN OUT [--PARAM VALUE]");
}

Runner add_mesh_command(CLI::App& app, const GlobalOptions& global) {
  return add_family(app, global, "mesh", {"surface.", "mesh."},
                    "Make or process a mesh: mesh METHOD IN OUT [--PARAM VALUE] (surface.* and "
                    "mesh.* stages)");
}

Runner add_segment_command(CLI::App& app, const GlobalOptions& global) {
  return add_family(app, global, "segment", {"segmentation."},
                    "Segment a cloud: segment METHOD IN OUT [--PARAM VALUE] (labels as the fields "
                    "segment_id or cluster_id; --split DIR: a file per segment)",
                    true);
}

Runner add_normals_command(CLI::App& app, const GlobalOptions& global) {
  const StageDefinition* stage = StageRegistry::builtin().find("features.normals");
  auto call = std::make_shared<FilterCall>();
  call->stage = stage;
  call->app = app.add_subcommand("normals", stage ? stage->description : "Estimate normals");
  if (stage != nullptr) add_stage_options(*call);
  return [call, &global]() {
    if (call->stage == nullptr) throw Error("this build has no features.normals stage");
    return run_call(*call, global);
  };
}

}  // namespace cloudforge::cli
