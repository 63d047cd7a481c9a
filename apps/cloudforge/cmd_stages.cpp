// `cloudforge stages [NAME] [--json]`: the stage registry and each stage's parameter schema.
#include <algorithm>
#include <cstdio>
#include <iostream>

#include "cli_context.hpp"
#include "cloudforge/core/error.hpp"
#include "cloudforge/pipeline/registry.hpp"

namespace cloudforge::cli {
namespace {

using namespace cloudforge::pipeline;

void print_stage(const StageDefinition& s) {
  std::printf("%s\n  %s\n", s.name.c_str(), s.description.c_str());
  std::string inputs;
  for (const PortSpec& p : s.inputs) {
    inputs += (inputs.empty() ? "" : ", ") + p.name + ": " + port_types_name(p.types) +
              (p.variadic ? " (one or more)" : "");
  }
  std::printf("  inputs:  %s\n  output:  %s\n", inputs.empty() ? "none" : inputs.c_str(),
              port_types_name(s.output).c_str());
  if (!s.extensions.empty()) {
    std::string ext;
    for (const auto& e : s.extensions) ext += (ext.empty() ? "" : " ") + e;
    std::printf("  files:   %s\n", ext.c_str());
  }
  if (!s.adds_attributes.empty()) {
    std::string a;
    for (const auto& e : s.adds_attributes) a += (a.empty() ? "" : ", ") + e;
    std::printf("  adds:    %s\n", a.c_str());
  }
  std::printf("  parameters:%s\n", s.params.empty() ? " none" : "");
  for (const ParamSpec& p : s.params) {
    const std::string def = p.required ? "required" : "default " + p.default_value.dump();
    std::printf("    %-16s %s%s%s; %s\n      %s\n", p.name.c_str(), param_type_name(p.type),
                p.unit.empty() ? "" : (" [" + p.unit + "]").c_str(), "", def.c_str(),
                (p.description + " (" + p.expectation() + ")").c_str());
  }
}

}  // namespace

Runner add_stages_command(CLI::App& app, const GlobalOptions&) {
  auto name = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  CLI::App* sub =
      app.add_subcommand("stages", "List pipeline stages, or show one stage's parameters");
  sub->add_option("name", *name, "A stage name, e.g. readers.pcd");
  sub->add_flag("--json", *json, "Print the schema as JSON (what the web editor reads)");
  return [name, json]() {
    const StageRegistry& r = StageRegistry::builtin();
    if (name->empty()) {
      if (*json) {
        nlohmann::json all = nlohmann::json::array();
        for (const auto* s : r.all()) all.push_back(s->to_json());
        std::cout << all.dump(2) << "\n";
      } else {
        int width = 0;  // the longest name, so every description starts in one column
        for (const auto* s : r.all()) width = std::max(width, static_cast<int>(s->name.size()));
        for (const auto* s : r.all())
          std::printf("%-*s %s\n", width, s->name.c_str(), s->description.c_str());
      }
      return 0;
    }
    const StageDefinition* s = r.find(*name);
    if (s == nullptr) {
      const std::string near = r.closest(*name);
      throw InvalidArgument("stage", "unknown stage '" + *name + "'" +
                                         (near.empty() ? "" : " (did you mean '" + near + "'?)"));
    }
    if (*json)
      std::cout << s->to_json().dump(2) << "\n";
    else
      print_stage(*s);
    return 0;
  };
}

}  // namespace cloudforge::cli
