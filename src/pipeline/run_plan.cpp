#include "pipeline/run_plan.hpp"

#include "cloudforge/core/error.hpp"

namespace cloudforge::pipeline::detail {

bool reads_a_file(const StageNode& node) {
  return node.definition->kind == StageKind::Reader && node.params.has("filename");
}

namespace {

// A stage that writes files of its own (a trajectory) runs again: a saved result has no files.
bool writes_files(const StageNode& node) {
  for (const std::string& param : node.definition->output_files) {
    const auto it = node.params.json().find(param);
    if (it != node.params.json().end() && it->is_string() && !it->get<std::string>().empty())
      return true;
  }
  return false;
}

}  // namespace

RunPlan plan_run(const Pipeline& p, const RunStore& store, bool reuse, const std::string& tool_id) {
  const std::size_t n = p.nodes.size();
  RunPlan plan{std::vector<Action>(n, Action::Run), std::vector<std::uint64_t>(n, 0),
               std::vector<std::optional<Data>>(n)};
  for (std::size_t i : p.order) {
    std::vector<std::uint64_t> in;
    for (std::size_t j : p.nodes[i].inputs) in.push_back(plan.keys[j]);
    plan.keys[i] = hash_stage(p.nodes[i], in, tool_id);
  }
  std::vector<bool> has_consumer(n, false), output_needed(n, false);
  for (const StageNode& node : p.nodes) {
    for (std::size_t j : node.inputs) has_consumer[j] = true;
  }
  for (auto it = p.order.rbegin(); it != p.order.rend(); ++it) {
    const std::size_t i = *it;
    const StageNode& node = p.nodes[i];
    const bool writer = node.definition->kind == StageKind::Writer;
    bool needs_inputs = true;
    if (writer && reuse && store.writer_done(node, plan.keys[i])) {
      plan.actions[i] = output_needed[i] ? Action::PassThrough : Action::Skip;
      needs_inputs = output_needed[i];
    } else if (!writer && has_consumer[i] && !output_needed[i]) {
      // Every writer's file must exist; anything else is needed only for what it feeds.
      plan.actions[i] = Action::Skip;
      needs_inputs = false;
    } else if (!writer && reuse && !reads_a_file(node) && !writes_files(node)) {
      // A saved output that cannot be read (e.g. cut short by a crash) is simply recomputed.
      try {
        plan.loaded[i] = store.load(node, plan.keys[i]);
      } catch (const Error&) {
      }
      if (plan.loaded[i]) {
        plan.actions[i] = Action::LoadSaved;
        needs_inputs = false;
      }
    }
    if (needs_inputs) {
      for (std::size_t j : node.inputs) output_needed[j] = true;
    }
  }
  return plan;
}

}  // namespace cloudforge::pipeline::detail
