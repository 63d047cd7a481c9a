#pragma once
// What a run in a run folder must do: every stage's key, and which stages run, which results are
// loaded and which are not needed at all (internal to pipeline/).
#include <optional>
#include <vector>

#include "pipeline/run_store.hpp"

namespace cloudforge::pipeline::detail {

enum class Action { Run, LoadSaved, PassThrough, Skip };

struct RunPlan {
  std::vector<Action> actions;
  std::vector<std::uint64_t> keys;
  std::vector<std::optional<Data>> loaded;  // the outputs of LoadSaved stages
};

// A file reader reads its file again rather than keep a copy: its input is already on disk.
bool reads_a_file(const StageNode& node);

// Keys every stage, then decides from the sinks back: a writer whose marker holds runs again
// only to pass its input on; a stage whose result is saved is loaded (when `reuse`); a stage
// nothing needs is skipped. Throws IoError when a reader's file cannot be hashed.
RunPlan plan_run(const Pipeline& p, const RunStore& store, bool reuse, const std::string& tool_id);

}  // namespace cloudforge::pipeline::detail
