#pragma once
// The pipeline fuzz target's input layout, shared with the suite that replays its findings:
// pipeline text, then optional override sections, a line "#set" followed by STAGE.PARAM=VALUE
// lines (--set) and a line "#var" followed by NAME=VALUE lines (--var).
#include <sstream>
#include <string>

#include "cloudforge/pipeline/pipeline.hpp"

namespace cloudforge::pipeline {

struct FuzzPipelineInput {
  std::string text;
  PipelineOverrides overrides;
};

inline FuzzPipelineInput split_fuzz_input(const std::string& input) {
  FuzzPipelineInput out{input, {}};
  const std::size_t at = input.find("\n#set\n");
  if (at == std::string::npos) return out;
  out.text = input.substr(0, at);
  std::istringstream lines(input.substr(at + 6));
  bool vars = false;
  for (std::string line; std::getline(lines, line);) {
    if (line == "#var") {
      vars = true;
      continue;
    }
    const std::size_t eq = line.find('=');
    if (eq == std::string::npos) continue;
    if (vars) {
      out.overrides.variables[line.substr(0, eq)] = line.substr(eq + 1);
    } else {
      out.overrides.set.emplace_back(line.substr(0, eq), line.substr(eq + 1));
    }
  }
  return out;
}

}  // namespace cloudforge::pipeline
