// The files a pipeline touches, checked before anything runs: nothing may overwrite an input,
// another output or an event log, and writers never create folders unless asked (--mkdir).
#include <filesystem>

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
};

}  // namespace

void check_files(const Pipeline& p, const FileChecks& checks) {
  std::vector<std::string> problems;
  auto add = [&](const File& f, const std::string& message) {
    problems.push_back(p.source + ": " + f.where + ": '" + detail::clipped(f.name) + "' " +
                       message);
  };
  std::vector<File> reads, writes;
  for (const StageNode& n : p.nodes) {
    if (!n.params.has("filename") || !n.params.json()["filename"].is_string()) continue;
    const StageKind kind = n.definition->kind;
    if (kind != StageKind::Reader && kind != StageKind::Writer) continue;
    const std::string file = n.params.text("filename");
    File f{file, canonical_of(file), n.json_path + ".filename",
           std::string(kind == StageKind::Reader ? "reader " : "writer ") + n.tag};
    (kind == StageKind::Reader ? reads : writes).push_back(std::move(f));
  }
  std::vector<File> logs;
  for (const auto& [flag, log] : checks.logs) {
    logs.push_back({log, canonical_of(log), flag, "the event log"});
  }
  std::vector<fs::path> to_create;
  for (std::size_t i = 0; i < writes.size(); ++i) {
    const File& w = writes[i];
    for (const File& r : reads) {
      if (r.canonical == w.canonical)
        add(w, "is also the input of " + r.owner + ": writing it would destroy the input");
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (writes[j].canonical == w.canonical) add(w, "is also written by " + writes[j].owner);
    }
    const fs::path folder = fs::path(w.name).parent_path();
    std::error_code ec;
    if (folder.empty() || fs::is_directory(folder, ec)) continue;
    if (fs::exists(folder, ec)) {
      add(w, "cannot be written: '" + detail::clipped(folder.string()) + "' is not a folder");
    } else if (checks.missing_folders == MissingFolders::Refuse) {
      add(w, "cannot be written: the folder '" + detail::clipped(folder.string()) +
                 "' does not exist (create it, or run with --mkdir)");
    } else if (checks.missing_folders == MissingFolders::Create) {
      to_create.push_back(folder);
    }
  }
  for (std::size_t i = 0; i < logs.size(); ++i) {
    const File& l = logs[i];
    for (const File& f : reads) {
      if (f.canonical == l.canonical)
        add(l, "is also the input of " + f.owner + ": the log would destroy it");
    }
    for (const File& f : writes) {
      if (f.canonical == l.canonical)
        add(l, "is also the output of " + f.owner + ": one would overwrite the other");
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (logs[j].canonical == l.canonical) add(l, "is written twice as an event log");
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
