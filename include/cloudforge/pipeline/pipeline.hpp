#pragma once
// Pipeline files: parsing, overrides and validation into a checked DAG of stages.
//
// A pipeline is JSON: a list of stages (or {"pipeline": [...]}) run in order, PDAL style. A stage
// is a filename string (a reader while no filter came before it, else — and always as the last of
// several stages — a writer, chosen by extension) or an object {"type": "filters.merge", "tag":
// "m", "inputs": ["a", "b"], params...}. A stage without "inputs" takes the previous stage, or all
// consecutive readers just before it.
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "cloudforge/core/error.hpp"
#include "cloudforge/pipeline/registry.hpp"

namespace cloudforge::pipeline {

// One problem, with where it lies as fields, so each front end names places in its own words
// (`--voxel-size` for `cloudforge filter`, `pipeline[1].voxel_size` for a pipeline file).
struct Problem {
  std::string source;  // the pipeline file ("p.json", or "p.json:3:14" for a JSON syntax error)
  std::string where;   // a JSON path ("pipeline[1].voxel_size") or an override ("--set a.b=1")
  std::string stage;   // the stage's type when the problem lies in one ("filters.voxel")
  std::size_t stage_index = kNoStage;  // its position in the pipeline
  std::string param;                   // the parameter, when it lies in one
  std::string value;    // what was given: an override's text, or the file a file check is about
  std::string message;  // what is wrong, without the place: "expected a number > 0, got \"x\""
  std::string hint;     // what to do about it, when something simple helps; may be empty
  // The other stage a conflict is with (a writer whose file is a reader's input), if any.
  std::size_t related_stage_index = kNoStage;

  static constexpr std::size_t kNoStage = static_cast<std::size_t>(-1);
  bool from_override() const { return where.rfind("--", 0) == 0; }
  std::string text() const;  // "source: where: message: hint"
};

struct StageNode {
  std::string tag;  // unique: the given tag, or the stage type (suffixed #2, #3 when repeated)
  std::string json_path;  // where it was declared: "pipeline[2]"
  const StageDefinition* definition = nullptr;
  ParamValues params;               // validated, defaults filled in
  std::vector<std::size_t> inputs;  // node indices, in port order
  PortTypes output = kPointCloud;   // the resolved output type
};

struct Pipeline {
  std::string source;              // file name (for messages)
  std::vector<StageNode> nodes;    // in declaration order
  std::vector<std::size_t> order;  // a topological order of `nodes`
  std::vector<Problem> warnings;   // e.g. an output nobody uses, a parameter that is ignored
};

struct PipelineOverrides {
  std::vector<std::pair<std::string, std::string>> set;  // "TAG_OR_TYPE.param" -> text value
  std::map<std::string, std::string> variables;          // replace ${name} in string values
  std::optional<std::string> input;                      // filename of the only reader
  std::optional<std::string> output;                     // filename of the only writer
  // Relative file names (path parameters, file patterns, other written files) are taken
  // against this folder, as if the run started there; empty: the working directory.
  std::filesystem::path base_dir;
};

// The parameters of `definition` that name files: every path-typed one, the file patterns it
// reads and the other files it writes.
std::vector<std::string> file_params(const StageDefinition& definition);

// Every problem found; nothing has run when this is thrown. what() is one problem per line.
class PipelineError : public Error {
 public:
  explicit PipelineError(std::vector<Problem> problems, bool usage = false);
  // A problem with the whole input (no JSON path): "source: message".
  PipelineError(const std::string& source, const std::string& message);
  const std::vector<Problem>& problems() const { return problems_; }
  // True when every problem lies in a command-line override (--set, --input, --output): the CLI
  // reports those as usage errors (exit 2).
  bool usage() const { return usage_; }

 private:
  std::vector<Problem> problems_;
  bool usage_ = false;
};

// Parses and validates `json_text`; throws PipelineError listing every problem with its JSON path
// ("p.json: pipeline[2].voxel_size: expected a number > 0, got \"abc\"").
Pipeline parse_pipeline(const std::string& json_text, const std::string& source,
                        const StageRegistry& registry = StageRegistry::builtin(),
                        const PipelineOverrides& overrides = {});
// The same from a file (IoError when it cannot be read).
Pipeline load_pipeline(const std::string& path,
                       const StageRegistry& registry = StageRegistry::builtin(),
                       const PipelineOverrides& overrides = {});

// What to do about a writer whose folder does not exist.
enum class MissingFolders {
  Refuse,  // a problem (the default everywhere: a typo must not create folders)
  Create,  // create them (`run --mkdir`), only once every other check has passed
  Allow,   // say nothing (`validate --mkdir`: the run will create them)
};

struct FileChecks {
  MissingFolders missing_folders = MissingFolders::Refuse;
  // Files the run itself writes (event logs): (how messages name it, "--events"; the file).
  std::vector<std::pair<std::string, std::string>> logs;
};

// Checks the files a run will read and write, comparing canonical paths: no writer may overwrite
// a reader's input, another writer's output or an event log, and every writer's folder must
// exist (see MissingFolders). Throws PipelineError listing every problem; creates folders only
// when there is none. Cost: one stat per file.
void check_files(const Pipeline& pipeline, const FileChecks& checks = {});

}  // namespace cloudforge::pipeline
