// Editor pipelines: validate's checks plus confinement to the workspace root.
#include "cloudforge/viewer/workspace_pipeline.hpp"

#include "cloudforge/io/file_pattern.hpp"
#include "cloudforge/pipeline/registry.hpp"
#include "cloudforge/viewer/path_safety.hpp"

namespace cloudforge::viewer {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using pipeline::Problem;

// A name as the user wrote it: the root that rebasing put in front is cut off again, wherever
// it appears (a message quotes the file and its folder).
std::string shown(std::string text, const fs::path& root) {
  const std::string prefix = root.string() + "/";
  for (std::size_t at; (at = text.find(prefix)) != std::string::npos;)
    text.erase(at, prefix.size());
  return text;
}

// The part of a file pattern (frames/*_depth.png) that names a folder, not a match.
std::string literal_part(const std::string& pattern) {
  const std::size_t glob = pattern.find_first_of("*?[");
  if (glob == std::string::npos) return pattern;
  const std::size_t slash = pattern.rfind('/', glob);
  return slash == std::string::npos ? "." : pattern.substr(0, slash == 0 ? 1 : slash);
}

// The tag each stage of the raw JSON gives itself, by index ("" when none or unreadable).
std::vector<std::string> given_tags(const std::string& text) {
  std::vector<std::string> tags;
  const json root = json::parse(text, nullptr, false);
  const json& stages = root.is_object() && root.contains("pipeline") ? root["pipeline"] : root;
  if (!stages.is_array()) return tags;
  for (const json& s : stages) {
    tags.push_back(s.is_object() && s.contains("tag") && s["tag"].is_string()
                       ? s["tag"].get<std::string>()
                       : "");
  }
  return tags;
}

json problem_json(const Problem& p, const std::vector<std::string>& tags, const fs::path& root) {
  const bool staged = p.stage_index != Problem::kNoStage;
  return {{"stage_index", staged ? json(p.stage_index) : json(nullptr)},
          {"tag", staged && p.stage_index < tags.size() ? tags[p.stage_index] : ""},
          {"stage", p.stage},
          {"param", p.param},
          {"where", p.where},
          {"message", shown(p.message, root)},
          {"hint", p.hint},
          {"text", shown(p.text(), root)}};
}

// Why a stage may not use `file` ("" when it may): outside the root, or in the server's own
// folder (other runs' records, and the cache a later run trusts instead of recomputing).
std::string refusal(const fs::path& root, const std::string& file) {
  const auto target = confine_under_root(root, file);
  if (!target) return "is outside the workspace (no '..', no absolute path or symlink out of it)";
  if (is_inside(root / ".cloudforge", *target)) {
    return "is in the server's own folder .cloudforge (run records and the stage cache)";
  }
  return "";
}

// Why a writer may not write `file`: besides the file itself, every existing file it may derive
// from the name beside it (NAME_3.pcd per label of split_field, NAME.mtl and NAME.png of a
// textured OBJ) is written through any link it is.
std::string output_refusal(const fs::path& root, const std::string& file) {
  if (std::string why = refusal(root, file); !why.empty()) return why;
  // The name as given, not a link's target: the writer derives names from what it was given.
  const fs::path given = fs::path(file).is_absolute() ? fs::path(file) : root / file;
  const std::string stem = given.stem().string();
  std::error_code ec;
  for (fs::directory_iterator it(given.parent_path(), ec), end; !ec && it != end;
       it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (!name.starts_with(stem + "_") && !name.starts_with(stem + ".")) continue;
    if (std::string why = refusal(root, it->path().string()); !why.empty()) {
      return "would also write '" + name + "' beside it, and that " + why;
    }
  }
  return "";
}

// Why a stage may not read the files of `pattern`: its folder, or any file it matches (each may
// be a link out, and a folder part may itself be a link, as wildcards there are not expanded).
std::string pattern_refusal(const fs::path& root, const std::string& pattern) {
  if (std::string why = refusal(root, literal_part(pattern)); !why.empty()) return why;
  const fs::path given(pattern);
  const std::string leaf = given.filename().string();
  if (leaf.find_first_of("*?") == std::string::npos) return refusal(root, pattern);
  const fs::path folder = given.has_parent_path() ? given.parent_path() : root;
  if (std::string why = refusal(root, folder.string()); !why.empty()) return why;
  std::error_code ec;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (!matches_pattern(name, leaf)) continue;
    if (std::string why = refusal(root, it->path().string()); !why.empty()) {
      return "matches '" + name + "', and that " + why;
    }
  }
  return "";
}

// Every file a stage names that lies outside `root`.
std::vector<Problem> files_outside(const pipeline::Pipeline& p, const fs::path& root) {
  std::vector<Problem> problems;
  for (std::size_t i = 0; i < p.nodes.size(); ++i) {
    const pipeline::StageNode& n = p.nodes[i];
    const auto& patterns = n.definition->input_patterns;
    const auto& outputs = n.definition->output_files;
    for (const std::string& param : pipeline::file_params(*n.definition)) {
      const json& value = n.params.json().value(param, json());
      if (!value.is_string() || value.get<std::string>().empty()) continue;
      const std::string file = value.get<std::string>();
      const bool pattern = std::find(patterns.begin(), patterns.end(), param) != patterns.end();
      const bool output = n.definition->kind == pipeline::StageKind::Writer ||
                          std::find(outputs.begin(), outputs.end(), param) != outputs.end();
      const std::string why = pattern  ? pattern_refusal(root, file)
                              : output ? output_refusal(root, file)
                                       : refusal(root, file);
      if (why.empty()) continue;
      problems.push_back(Problem{.source = p.source,
                                 .where = n.json_path + "." + param,
                                 .stage = n.definition->name,
                                 .stage_index = i,
                                 .param = param,
                                 .value = file,
                                 .message = "'" + shown(file, root) + "' " + why,
                                 .hint = "name a file under the workspace folder"});
    }
  }
  return problems;
}

}  // namespace

WorkspaceCheck check_in_workspace(const std::string& json_text, const std::string& source,
                                  const fs::path& root,
                                  const std::vector<std::pair<std::string, std::string>>& logs) {
  WorkspaceCheck out;
  std::vector<std::string> tags = given_tags(json_text);
  json problems = json::array(), warnings = json::array();
  std::error_code ec;
  const fs::path canonical_root = fs::canonical(root, ec);
  try {
    pipeline::PipelineOverrides overrides;
    overrides.base_dir = ec ? root : canonical_root;
    pipeline::Pipeline p =
        pipeline::parse_pipeline(json_text, source, pipeline::StageRegistry::builtin(), overrides);
    tags.clear();
    json stages = json::array();
    for (const pipeline::StageNode& n : p.nodes) {
      tags.push_back(n.tag);
      json inputs = json::array();
      for (std::size_t j : n.inputs) inputs.push_back(p.nodes[j].tag);
      stages.push_back({{"tag", n.tag}, {"type", n.definition->name}, {"inputs", inputs}});
    }
    out.report["stages"] = stages;
    for (const Problem& w : p.warnings) warnings.push_back(problem_json(w, tags, canonical_root));
    const std::vector<Problem> outside = files_outside(p, canonical_root);
    if (!outside.empty()) throw pipeline::PipelineError(outside);
    pipeline::check_files(p, {.missing_folders = pipeline::MissingFolders::Refuse, .logs = logs});
    out.pipeline = std::move(p);
  } catch (const pipeline::PipelineError& e) {
    for (const Problem& problem : e.problems()) {
      problems.push_back(problem_json(problem, tags, canonical_root));
    }
  } catch (const Error& e) {
    problems.push_back({{"stage_index", nullptr}, {"message", shown(e.what(), canonical_root)}});
  }
  out.report["ok"] = problems.empty();
  out.report["problems"] = problems;
  out.report["warnings"] = warnings;
  return out;
}

}  // namespace cloudforge::viewer
