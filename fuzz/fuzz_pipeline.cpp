// libFuzzer entry for the pipeline front end: JSON text, overrides and validation against the
// real stage registry. Any bytes must validate or throw PipelineError, never crash or throw
// anything else. Lines after a line "#set" are --set overrides (STAGE.PARAM=VALUE), lines after
// "#var" are --var NAME=VALUE, so those paths are fuzzed too.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "cloudforge/pipeline/pipeline.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace cloudforge::pipeline;
  const std::string input(reinterpret_cast<const char*>(data), size);
  std::string text = input;
  PipelineOverrides overrides;
  if (const std::size_t at = input.find("\n#set\n"); at != std::string::npos) {
    text = input.substr(0, at);
    std::istringstream lines(input.substr(at + 6));
    bool vars = false;
    for (std::string line; std::getline(lines, line);) {
      if (line == "#var") {
        vars = true;
        continue;
      }
      const std::size_t eq = line.find('=');
      if (eq == std::string::npos) continue;
      if (vars)
        overrides.variables[line.substr(0, eq)] = line.substr(eq + 1);
      else
        overrides.set.emplace_back(line.substr(0, eq), line.substr(eq + 1));
    }
  }
  try {
    (void)parse_pipeline(text, "fuzz.json", StageRegistry::builtin(), overrides);
  } catch (const PipelineError&) {
  }
  return 0;
}
