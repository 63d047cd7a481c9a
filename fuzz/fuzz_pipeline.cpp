// libFuzzer entry for the pipeline front end: JSON text, overrides and validation against the
// real stage registry. Any bytes must validate or throw PipelineError, never crash or throw
// anything else. Lines after a line "#set" are --set overrides (STAGE.PARAM=VALUE), lines after
// "#var" are --var NAME=VALUE, so those paths are fuzzed too.
#include <cstddef>
#include <cstdint>
#include <string>

#include "cloudforge/pipeline/pipeline.hpp"
#include "pipeline_fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace cloudforge::pipeline;
  const FuzzPipelineInput input =
      split_fuzz_input(std::string(reinterpret_cast<const char*>(data), size));
  try {
    (void)parse_pipeline(input.text, "fuzz.json", StageRegistry::builtin(), input.overrides);
  } catch (const PipelineError&) {
  }
  return 0;
}
