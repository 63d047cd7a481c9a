#include "signal_cleanup.hpp"

#include <unistd.h>

#include <csignal>

#include "cloudforge/io/temporary_files.hpp"

namespace cloudforge::cli {
namespace {

// Only async-signal-safe calls: unlink (inside remove_temporary_files), write and _exit.
extern "C" void on_terminating_signal(int signal_number) {
  cloudforge::remove_temporary_files();
  constexpr char kMessage[] = "cloudforge: interrupted; partial output removed\n";
  [[maybe_unused]] const ssize_t ignored = ::write(STDERR_FILENO, kMessage, sizeof(kMessage) - 1);
  ::_exit(128 + signal_number);  // the shell's convention: 130 for SIGINT, 143 for SIGTERM
}

}  // namespace

void install_signal_cleanup() {
  struct sigaction action {};
  action.sa_handler = on_terminating_signal;
  sigemptyset(&action.sa_mask);
  ::sigaction(SIGINT, &action, nullptr);
  ::sigaction(SIGTERM, &action, nullptr);
  ::sigaction(SIGHUP, &action, nullptr);  // the terminal or the ssh session went away: 129
}

}  // namespace cloudforge::cli
