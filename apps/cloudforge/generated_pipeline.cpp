// A pipeline built from a command's flags, run with the terminal's progress bar and notes.
#include "generated_pipeline.hpp"

#include "cloudforge/core/error.hpp"
#include "cloudforge/pipeline/events.hpp"
#include "cloudforge/pipeline/pipeline.hpp"
#include "cloudforge/pipeline/registry.hpp"

namespace cloudforge::cli {

pipeline::RunReport run_generated_pipeline(const nlohmann::json& stages, const std::string& label,
                                           const GlobalOptions& global, std::string* last_message) {
  const pipeline::Pipeline p =
      pipeline::parse_pipeline(stages.dump(), label, pipeline::StageRegistry::builtin());
  pipeline::check_files(p);
  ProgressBar bar(label, global.quiet);
  pipeline::RunOptions run;
  const std::string first = p.nodes.empty() ? std::string() : p.nodes[0].tag;
  run.sinks.push_back([progress = bar.progress(), &global, last_message,
                       first](const nlohmann::json& e) {
    using namespace pipeline::events;
    if (is(e, kProgress) && progress.report) progress.report(e["fraction"], "");
    if (is(e, kProgress) && last_message != nullptr && e.value("stage", std::string()) == first) {
      const std::string message = e.value("message", std::string());
      if (!message.empty()) *last_message = message;
    }
    // What the output format cannot store (an .xyz drops the layout), as convert says it.
    if (is(e, kWarning)) note(global, "note: " + e.value("message", std::string()));
  });
  pipeline::RunReport r = pipeline::run_pipeline(p, run);
  if (!r.ok) throw Error(r.error);
  return r;
}

nlohmann::json auto_writer(const std::string& output, const WriteOptions& write) {
  nlohmann::json writer{{"type", "writers.auto"}, {"filename", output}, {"force", write.force}};
  if (write.encoding) writer["encoding"] = std::string(encoding_name(*write.encoding));
  return writer;
}

}  // namespace cloudforge::cli
