#pragma once
// What every command does on SIGINT / SIGTERM unless it handles them itself (run, view, serve):
// (and SIGHUP) remove the temporary files of the writes in progress, then exit 130 / 143 (129).
namespace cloudforge::cli {

// Installs the handlers; call again to restore them after a command's own handlers.
void install_signal_cleanup();

}  // namespace cloudforge::cli
