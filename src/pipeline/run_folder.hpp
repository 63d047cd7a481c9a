#pragma once
// The run folder as the executor uses it: the plan, each stage's result and report kept under
// its key, cached stages reported from what their run kept, and the size budget (internal).
#include <optional>
#include <string>
#include <vector>

#include "cloudforge/pipeline/executor.hpp"
#include "pipeline/run_plan.hpp"

namespace cloudforge::pipeline::detail {

class RunFolder {
 public:
  // Creates the folder; throws IoError when it cannot.
  RunFolder(const Pipeline& p, const RunOptions& o);

  // Keys every stage and plans the run (run_plan.hpp); throws Error.
  RunPlan plan();
  // Saves a stage's result: a writer's marker, another stage's output (not a file reader's).
  void keep(std::size_t i, const Data& out) const;
  // Kept beside the result, so that a cached stage is reported as fully as a fresh one.
  void keep_report(std::size_t i, const StageReport& r) const noexcept;
  // A cached stage's summary (of `out` when loaded) and preview, from the run that made it.
  void report_cached(std::size_t i, const std::optional<Data>& out, StageReport& r) const;
  // A decimated copy of `out` for the viewer; its path. Throws Error.
  std::string write_preview(std::size_t i, const Data& out) const;
  // After any run: this pipeline's results stay, earlier runs' within the budget. Throws.
  void keep_within_budget(CacheReport& cache) const;

 private:
  const Pipeline& p_;
  const RunOptions& o_;
  RunStore store_;
  std::vector<std::uint64_t> keys_;
};

}  // namespace cloudforge::pipeline::detail
