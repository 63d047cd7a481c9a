// Replays every pipeline input that ever crashed the front end
// (tests/fixtures/fuzz_regressions/pipeline/, fed as fuzz/fuzz_pipeline.cpp feeds them): each
// must validate or throw PipelineError, nothing else.
#include <filesystem>
#include <sstream>

#include <gtest/gtest.h>

#include "cloudforge/pipeline/pipeline.hpp"
#include "test_support.hpp"

using namespace cloudforge;
using namespace cloudforge::pipeline;

namespace {

// The fuzz target's input layout: pipeline text, then optional "#set" / "#var" override lines.
void parse_like_the_fuzzer(const std::string& input) {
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
  (void)parse_pipeline(text, "fuzz.json", StageRegistry::builtin(), overrides);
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
