// Replays every pipeline input that ever crashed the front end
// (tests/fixtures/fuzz_regressions/pipeline/, fed as fuzz/fuzz_pipeline.cpp feeds them): each
// must validate or throw PipelineError, nothing else.
#include <filesystem>

#include <gtest/gtest.h>

#include "cloudforge/pipeline/pipeline.hpp"
#include "pipeline_fuzz_input.hpp"
#include "support/test_support.hpp"

using namespace cloudforge;
using namespace cloudforge::pipeline;

namespace {

void parse_like_the_fuzzer(const std::string& bytes) {
  const FuzzPipelineInput input = split_fuzz_input(bytes);
  (void)parse_pipeline(input.text, "fuzz.json", StageRegistry::builtin(), input.overrides);
}

}  // namespace

TEST(FuzzRegressions, PipelineInputs) {
  const std::filesystem::path dir =
      std::filesystem::path(CLOUDFORGE_FIXTURES_DIR) / "fuzz_regressions" / "pipeline";
  std::size_t replayed = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    SCOPED_TRACE(entry.path().string());
    try {
      parse_like_the_fuzzer(test::read_bytes(entry.path().string()));
    } catch (const PipelineError&) {
      // A clear error is the right answer.
    }
    ++replayed;
  }
  EXPECT_GE(replayed, 2u);  // the deep-nesting inputs of issue 11 at least
}
