#pragma once
// Pipelines from the browser editor, checked as `cloudforge validate` checks them (the same
// library calls) and confined to the workspace: relative file names are taken against the
// workspace root, and every file a stage reads or writes must lie inside it.
#include <filesystem>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "cloudforge/pipeline/pipeline.hpp"

namespace cloudforge::viewer {

struct WorkspaceCheck {
  std::optional<pipeline::Pipeline> pipeline;  // set when there is no problem
  // {"ok", "problems": [{stage_index, tag, stage, param, where, message, hint, text}],
  //  "warnings": [...], "stages": [{tag, type, inputs: [tags]}] (when it parsed)}
  nlohmann::json report;
};

// Parses `json_text` (named `source` in messages) with file names under `root`, checks that no
// file lies outside it, then checks the files as validate does (`logs`: event logs the run will
// write). Never throws for a problem in the pipeline.
WorkspaceCheck check_in_workspace(
    const std::string& json_text, const std::string& source, const std::filesystem::path& root,
    const std::vector<std::pair<std::string, std::string>>& logs = {});

}  // namespace cloudforge::viewer
