#pragma once
// Commands that are one pipeline in disguise (rgbd, fuse): the stages they build from their
// flags, validated and run as `cloudforge run` would, with the progress bar fed and warnings
// printed as notes.
#include <nlohmann/json.hpp>
#include <string>

#include "cli_context.hpp"
#include "cloudforge/io/io.hpp"
#include "cloudforge/pipeline/executor.hpp"

namespace cloudforge::cli {

// Parses `stages` (a JSON array), checks its files (an output may not replace an input), runs
// it and throws Error with the run's error when it fails.
// `last_message`, when given, receives the last progress message of the first stage (what it
// said it did: "3 of 3 frames fused, ...").
pipeline::RunReport run_generated_pipeline(const nlohmann::json& stages, const std::string& label,
                                           const GlobalOptions& global,
                                           std::string* last_message = nullptr);

// The writers.auto stage for OUT with the shared write flags.
nlohmann::json auto_writer(const std::string& output, const WriteOptions& write);

}  // namespace cloudforge::cli
