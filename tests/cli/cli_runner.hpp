#pragma once
// Runs the cloudforge binary as a user would, for the CLI tests.
#include <string>

namespace cloudforge::test {

struct CliResult {
  int code = -1;  // exit status, or 128 + signal
  std::string out, err;
};

// Runs `cloudforge ARGS` (a shell-quoted string) after the shell text `prefix` (e.g. "cd DIR &&
// "), capturing both streams. Under `timeout 120`: a regression that blocks (a FIFO input) fails
// instead of hanging the suite.
CliResult run_cli(const std::string& args, const std::string& prefix = "");

}  // namespace cloudforge::test
