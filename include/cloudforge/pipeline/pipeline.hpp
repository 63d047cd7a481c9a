#pragma once
// Pipeline files: parsing, overrides and validation into a checked DAG of stages.
//
// A pipeline is JSON: a list of stages (or {"pipeline": [...]}) run in order, PDAL style. A stage
// is a filename string (a reader while no filter came before it, else — and always as the last of
// several stages — a writer, chosen by extension) or an object {"type": "filters.merge", "tag": "m", "inputs": ["a", "b"], params...}.
// A stage without "inputs" takes the previous stage, or all consecutive readers just before it.
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "cloudforge/core/error.hpp"
#include "cloudforge/pipeline/registry.hpp"

namespace cloudforge::pipeline {

struct StageNode {
  std::string tag;        // unique: the given tag, or the stage type (suffixed #2, #3 when repeated)
  std::string json_path;  // where it was declared: "pipeline[2]"
  const StageDefinition* definition = nullptr;
  ParamValues params;                // validated, defaults filled in
  std::vector<std::size_t> inputs;   // node indices, in port order
  PortTypes output = kPointCloud;    // the resolved output type
};

struct Pipeline {
  std::string source;                // file name (for messages)
  std::vector<StageNode> nodes;      // in declaration order
  std::vector<std::size_t> order;    // a topological order of `nodes`
  std::vector<std::string> warnings; // e.g. an output nobody uses
};

struct PipelineOverrides {
  std::vector<std::pair<std::string, std::string>> set;  // "TAG_OR_TYPE.param" -> text value
  std::map<std::string, std::string> variables;          // replace ${name} in string values
  std::optional<std::string> input;                      // filename of the only reader
  std::optional<std::string> output;                     // filename of the only writer
};

// Every problem found, one message per line; nothing has run when this is thrown.
class PipelineError : public Error {
 public:
  explicit PipelineError(std::vector<std::string> problems);
  const std::vector<std::string>& problems() const { return problems_; }

 private:
  std::vector<std::string> problems_;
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

}  // namespace cloudforge::pipeline
