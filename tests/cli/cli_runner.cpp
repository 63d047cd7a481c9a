#include "cli/cli_runner.hpp"

#include <sys/wait.h>

#include <cstdlib>

#include "support/test_support.hpp"

namespace cloudforge::test {

CliResult run_cli(const std::string& args, const std::string& prefix) {
  TempDir dir;
  const std::string out = dir.file("out"), err = dir.file("err");
  const std::string cmd = prefix + "timeout 120 " + std::string(CLOUDFORGE_CLI_PATH) + " " + args +
                          " >" + out + " 2>" + err;
  const int status = std::system(cmd.c_str());
  CliResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = read_bytes(out);
  r.err = read_bytes(err);
  return r;
}

}  // namespace cloudforge::test
