#include "pipeline/run_folder.hpp"

#include <limits>
#include <set>

namespace cloudforge::pipeline::detail {

RunFolder::RunFolder(const Pipeline& p, const RunOptions& o)
    : p_(p), o_(o), store_(o.workdir), keys_(p.nodes.size(), 0) {}

RunPlan RunFolder::plan() {
  RunPlan plan = plan_run(p_, store_, o_.reuse, o_.tool_id.empty() ? tool_build_id() : o_.tool_id);
  keys_ = plan.keys;
  return plan;
}

void RunFolder::keep(std::size_t i, const Data& out) const {
  const StageNode& node = p_.nodes[i];
  if (node.definition->kind == StageKind::Writer) {
    store_.mark_writer_done(node, keys_[i]);
  } else if (!reads_a_file(node)) {
    store_.save(keys_[i], out);
  }
}

void RunFolder::keep_report(std::size_t i, const StageReport& r) const noexcept {
  try {
    store_.save_report(
        keys_[i],
        {{"tag", r.tag}, {"type", r.type}, {"summary", r.summary}, {"preview", r.preview}});
  } catch (const std::exception&) {
    // Only a later run's report of this stage, when cached, would be poorer.
  }
}

void RunFolder::report_cached(std::size_t i, const std::optional<Data>& out, StageReport& r) const {
  const auto saved = store_.load_report(keys_[i]);
  if (out)
    r.summary = summarize_data(*out);
  else if (saved)
    r.summary = saved->value("summary", nlohmann::json());
  if (saved && saved->contains("preview") && (*saved)["preview"].is_string()) {
    const std::string path = (*saved)["preview"];
    std::error_code ec;
    if (!path.empty() && std::filesystem::exists(path, ec)) r.preview = path;
  }
}

std::string RunFolder::write_preview(std::size_t i, const Data& out) const {
  return store_.write_preview(p_.nodes[i], keys_[i], out, o_.preview_points);
}

void RunFolder::keep_within_budget(CacheReport& cache) const {
  const std::uint64_t budget =
      o_.keep_intermediate ? std::numeric_limits<std::uint64_t>::max() : o_.cache_budget_bytes;
  const CacheUse use =
      store_.keep_within(budget, std::set<std::uint64_t>(keys_.begin(), keys_.end()));
  cache.bytes = use.bytes;
  cache.results = use.results;
  cache.evicted = use.evicted;
}

}  // namespace cloudforge::pipeline::detail
