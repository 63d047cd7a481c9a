// The files a pipeline touches, checked before anything runs: nothing may overwrite an input,
// another output or an event log, and writers never create folders unless asked (--mkdir).
#include <unistd.h>

#include <cctype>
#include <filesystem>

#include "cloudforge/core/error.hpp"
#include "cloudforge/io/file_pattern.hpp"
#include "cloudforge/io/format.hpp"
#include "cloudforge/io/io.hpp"
#include "cloudforge/pipeline/pipeline.hpp"
#include "pipeline/json_text.hpp"

namespace cloudforge::pipeline {
namespace {

namespace fs = std::filesystem;

// The same file whatever the spelling (./a.pcd, dir/../a.pcd, a symlink to it).
fs::path canonical_of(const std::string& file) {
  std::error_code ec;
  fs::path p = fs::weakly_canonical(fs::absolute(file), ec);
  return ec ? fs::absolute(file).lexically_normal() : p;
}

struct File {
  std::string name;  // as written
  fs::path canonical;
  std::string where;  // "pipeline[3].filename" or "--events"
  std::string owner;  // "reader a", "writer b", "the event log"
  std::string stage;  // the reader's or writer's type; empty for a log
  std::size_t stage_index = Problem::kNoStage;
  std::string param = "filename";  // the stage's parameter naming it
  bool honours_force = true;       // a writer's `force` applies to it
  bool conflicts_only = false;     // a texture's sidecar: written only with a texture
};

// The sidecars an OBJ writer adds for a textured mesh: STEM.mtl and STEM.png beside it.
std::vector<std::string> obj_sidecars(const std::string& file) {
  const fs::path path(file);
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext != ".obj") return {};
  fs::path mtl = path, png = path;
  return {mtl.replace_extension(".mtl").string(), png.replace_extension(".png").string()};
}

// One file under two names: the same canonical path, or (both existing) the same device and
// inode, which also catches hard links.
bool same_file(const File& a, const File& b) {
  if (a.canonical == b.canonical) return true;
  std::error_code ec;
  return fs::equivalent(a.canonical, b.canonical, ec) && !ec;
}

// Why an existing file may not be replaced by an event log, or "" when it may: a log is
// truncated in place, so it must not land on data, on something that is not a file, or on a
// file the user made read-only.
std::string log_target_problem(const File& log) {
  std::error_code ec;
  const fs::file_status status = fs::status(log.canonical, ec);
  if (ec || !fs::exists(status)) return "";
  if (!fs::is_regular_file(status)) return "is not a regular file (a folder, FIFO or device)";
  if (::access(log.canonical.c_str(), W_OK) != 0) return "is read-only";
  try {
    format_from_extension(log.name);
    return "is a data file (its extension is a cloud or mesh format): give the log a .jsonl name";
  } catch (const Error&) {
  }
  return "";
}

}  // namespace

void check_files(const Pipeline& p, const FileChecks& checks) {
  std::vector<Problem> problems;
  auto add = [&](const File& f, const std::string& message,
                 const File* related = nullptr) -> Problem& {
    Problem& problem = problems.emplace_back();
    if (related != nullptr) problem.related_stage_index = related->stage_index;
    problem.value = f.name;
    problem.source = p.source;
    problem.where = f.where;
    problem.stage = f.stage;
    problem.stage_index = f.stage_index;
    if (f.stage_index != Problem::kNoStage) problem.param = f.param;
    problem.message = "'" + detail::clipped(f.name) + "' " + message;
    return problem;
  };
  std::vector<File> reads, writes;
  for (const StageNode& n : p.nodes) {
    const StageKind kind = n.definition->kind;
    const auto index = static_cast<std::size_t>(&n - p.nodes.data());
    const std::string role = kind == StageKind::Writer ? "writer " : "stage ";
    auto file_of = [&](const std::string& name, const std::string& param) {
      return File{name,         canonical_of(name), n.json_path + "." + param,
                  role + n.tag, n.definition->name, index,
                  param};
    };
    const nlohmann::json& values = n.params.json();
    for (const ParamSpec& spec : n.definition->params) {
      const auto it = values.find(spec.name);
      if (it == values.end() || !it->is_string() || it->get<std::string>().empty()) continue;
      const std::string value = it->get<std::string>();
      if (kind == StageKind::Writer && spec.name == "filename") {
        writes.push_back(file_of(value, spec.name));
        for (const std::string& sidecar : obj_sidecars(value)) {
          File f = file_of(sidecar, spec.name);
          f.owner += " (its texture's " + fs::path(sidecar).extension().string() + ")";
          f.conflicts_only = true;
          writes.push_back(std::move(f));
        }
      } else if (spec.type == ParamType::Path) {
        reads.push_back(file_of(value, spec.name));
        if (kind == StageKind::Reader) reads.back().owner = "reader " + n.tag;
      }
    }
    for (const std::string& param : n.definition->input_patterns) {
      const auto it = values.find(param);
      if (it == values.end() || !it->is_string() || it->get<std::string>().empty()) continue;
      try {
        for (const std::string& f : match_files(it->get<std::string>())) {
          reads.push_back(file_of(f, param));
        }
      } catch (const Error&) {
        // Nothing matching is the stage's own error when it runs, with the pattern.
      }
    }
    for (const std::string& param : n.definition->output_files) {
      const auto it = values.find(param);
      if (it == values.end() || !it->is_string() || it->get<std::string>().empty()) continue;
      File f = file_of(it->get<std::string>(), param);
      f.honours_force = false;
      writes.push_back(std::move(f));
    }
  }
  std::vector<File> logs;
  for (const auto& [flag, log] : checks.logs) {
    logs.push_back({log, canonical_of(log), flag, "the event log", "", Problem::kNoStage});
  }
  std::vector<fs::path> to_create;
  for (std::size_t i = 0; i < writes.size(); ++i) {
    const File& w = writes[i];
    for (const File& r : reads) {
      if (same_file(r, w)) {
        add(w,
            (w.conflicts_only ? "would hold the OBJ's texture, but is also the input of "
                              : "is also the input of ") +
                r.owner + ": writing it would destroy the input",
            &r);
      }
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (same_file(writes[j], w)) add(w, "is also written by " + writes[j].owner);
    }
    if (w.conflicts_only) continue;
    const fs::path folder = fs::path(w.name).parent_path();
    std::error_code ec;
    if (folder.empty() || fs::is_directory(folder, ec)) {
      // A read-only target or folder fails now, not after the work before the writer.
      const nlohmann::json& force = p.nodes[w.stage_index].params.json()["force"];
      if (std::string why =
              write_problem(w.name, w.honours_force && force.is_boolean() && force.get<bool>());
          !why.empty()) {
        // --force is a writer's; a stage's other outputs are never forced.
        if (const auto hint = why.find(" (use --force"); !w.honours_force && hint != why.npos) {
          why = why.substr(0, hint) + " (make it writable, or name another file)";
        }
        add(w, why);
      }
      continue;
    }
    if (fs::exists(folder, ec)) {
      add(w, "cannot be written: '" + detail::clipped(folder.string()) + "' is not a folder");
    } else if (checks.missing_folders == MissingFolders::Refuse) {
      add(w,
          "cannot be written: the folder '" + detail::clipped(folder.string()) + "' does not exist")
          .hint = "create it, or run with --mkdir";
    } else if (checks.missing_folders == MissingFolders::Create) {
      to_create.push_back(folder);
    }
  }
  const File pipeline_file{p.source, canonical_of(p.source), "", "the pipeline file"};
  for (std::size_t i = 0; i < logs.size(); ++i) {
    const File& l = logs[i];
    if (same_file(pipeline_file, l)) add(l, "is the pipeline file: the log would destroy it");
    if (const std::string why = log_target_problem(l); !why.empty()) add(l, why);
    for (const File& f : reads) {
      if (same_file(f, l)) add(l, "is also the input of " + f.owner + ": the log would destroy it");
    }
    for (const File& f : writes) {
      if (same_file(f, l))
        add(l, "is also the output of " + f.owner + ": one would overwrite the other");
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (same_file(logs[j], l)) add(l, "is written twice as an event log");
    }
  }
  if (!problems.empty()) throw PipelineError(problems);
  for (const fs::path& folder : to_create) {
    std::error_code ec;
    fs::create_directories(folder, ec);
    if (ec) throw IoError(folder.string(), "cannot create the folder: " + ec.message());
  }
}

}  // namespace cloudforge::pipeline
