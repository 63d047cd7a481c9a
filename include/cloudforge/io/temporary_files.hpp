#pragma once
// Cleaning up after an interrupted write: every atomic write (see io.hpp) keeps its temporary
// file in a process-wide registry until it is renamed into place or removed.
namespace cloudforge {

// Unlinks the temporary file of every write in progress, in any thread, using only
// async-signal-safe calls (unlink on paths stored in advance), so a SIGINT/SIGTERM handler may
// call it before _exit. The interrupted writes can no longer commit. Cost: O(open writes).
void remove_temporary_files() noexcept;

}  // namespace cloudforge
