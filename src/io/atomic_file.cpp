#include "io/atomic_file.hpp"

#include <array>
#include <atomic>
#include <cerrno>
#include <climits>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include <pthread.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/io/temporary_files.hpp"

namespace cloudforge::io::detail {
namespace {

namespace fs = std::filesystem;

std::string errno_text(int err) {
  return std::strerror(err);
}

// Registry of live temporary files. A signal handler reads it, so it is fixed-size, lock-free
// and holds plain char arrays: a slot is Free, Filling (path being copied) or Live.
enum SlotState : int { kFree = 0, kFilling = 1, kLive = 2 };
struct TempSlot {
  std::atomic<int> state{kFree};
  char path[PATH_MAX] = {};
};
constexpr std::size_t kSlots = 64;  // concurrent writes beyond this are cleaned by RAII only
std::array<TempSlot, kSlots> g_slots;
static_assert(std::atomic<int>::is_always_lock_free);

int register_temporary(const std::string& path) {
  if (path.size() >= PATH_MAX) return -1;
  for (std::size_t i = 0; i < kSlots; ++i) {
    int expected = kFree;
    if (!g_slots[i].state.compare_exchange_strong(expected, kFilling)) continue;
    std::memcpy(g_slots[i].path, path.c_str(), path.size() + 1);
    g_slots[i].state.store(kLive);
    return static_cast<int>(i);
  }
  return -1;
}

void unregister_temporary(int slot) {
  if (slot >= 0) g_slots[static_cast<std::size_t>(slot)].state.store(kFree);
}

// `target` with every symlink followed (a dangling link gives the path it names), so writing
// replaces the file the link points to and the link stays a link.
std::string follow_symlinks(const std::string& target) {
  fs::path path(target);
  for (int hops = 0; hops < 40; ++hops) {
    std::error_code ec;
    if (!fs::is_symlink(fs::symlink_status(path, ec))) return path.string();
    const fs::path next = fs::read_symlink(path, ec);
    if (ec) throw IoError(target, "cannot read the symbolic link: " + ec.message());
    path = next.is_absolute() ? next : path.parent_path() / next;
  }
  throw IoError(target, "too many levels of symbolic links");
}

// Why replacing the resolved target would fail, or "" (its folder is checked by the caller).
std::string target_problem(const std::string& resolved, bool force) {
  struct stat existing {};
  if (::stat(resolved.c_str(), &existing) != 0) return "";
  if (S_ISDIR(existing.st_mode)) return "is a directory, cannot write a file there";
  if (!S_ISREG(existing.st_mode)) {
    return "is not a regular file (a FIFO or a device), refusing to replace it";
  }
  // No write bit at all means read-only even to root, whom access() lets write anything.
  const bool read_only = (existing.st_mode & (S_IWUSR | S_IWGRP | S_IWOTH)) == 0 ||
                         (::access(resolved.c_str(), W_OK) != 0 && errno == EACCES);
  if (read_only && !force)
    return "is read-only; refusing to replace it (use --force to replace it)";
  return "";
}

}  // namespace

std::string write_target_problem(const std::string& target, bool force) {
  const std::string resolved = follow_symlinks(target);
  if (std::string why = target_problem(resolved, force); !why.empty()) return why;
  const fs::path path(resolved);
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  std::error_code ec;
  // A missing folder is the caller's question (refused, or created with --mkdir).
  if (fs::is_directory(dir, ec) && ::access(dir.c_str(), W_OK | X_OK) != 0) {
    return "cannot be written: the folder '" + dir.string() + "' is not writable";
  }
  return "";
}

AtomicFile::AtomicFile(const std::string& target, const AtomicFileOptions& options)
    : target_(target), resolved_(follow_symlinks(target)) {
  const fs::path target_path(resolved_);
  if (std::string why = target_problem(resolved_, options.force); !why.empty()) {
    throw IoError(target, why);
  }
  struct stat existing {};
  const bool exists = ::stat(resolved_.c_str(), &existing) == 0;
  const fs::path dir = target_path.has_parent_path() ? target_path.parent_path() : fs::path(".");
  std::string pattern = (dir / ("." + target_path.filename().string() + ".tmp-XXXXXX")).string();
  // SIGINT/SIGTERM/SIGHUP wait while the file exists unregistered, so the cleanup never misses it.
  sigset_t terminating, previous;
  sigemptyset(&terminating);
  sigaddset(&terminating, SIGINT);
  sigaddset(&terminating, SIGTERM);
  sigaddset(&terminating, SIGHUP);  // the CLI cleans up on SIGHUP too
  ::pthread_sigmask(SIG_BLOCK, &terminating, &previous);
  const int fd = ::mkstemp(pattern.data());
  const int err = errno;
  if (fd >= 0) slot_ = register_temporary(pattern);
  ::pthread_sigmask(SIG_SETMASK, &previous, nullptr);
  if (fd < 0) {
    throw IoError(target, "cannot create a file in " + dir.string() + ": " + errno_text(err));
  }
  temp_ = pattern;
  if (exists) {
    // The replacement keeps who may read it: the old file's owner (where we may) and mode.
    if (::fchown(fd, existing.st_uid, existing.st_gid) != 0) {
      [[maybe_unused]] const int ignored = ::fchown(fd, static_cast<uid_t>(-1), existing.st_gid);
    }
    ::fchmod(fd, existing.st_mode & 07777);
  } else {
    // mkstemp creates 0600; give a new file the permissions a plain create would.
    const mode_t mask = ::umask(0);
    ::umask(mask);
    ::fchmod(fd, 0666 & ~mask);
  }
  file_ = ::fdopen(fd, "wb");
  if (file_ == nullptr) {
    ::close(fd);
    ::unlink(temp_.c_str());
    unregister_temporary(slot_);
    throw IoError(target, "cannot open temporary file");
  }
  std::setvbuf(file_, nullptr, _IOFBF, 1 << 20);
}

AtomicFile::~AtomicFile() {
  if (file_ != nullptr) std::fclose(file_);
  if (!committed_ && !temp_.empty()) ::unlink(temp_.c_str());
  unregister_temporary(slot_);
}

void AtomicFile::write(const void* data, std::size_t size) {
  if (size == 0) return;
  if (std::fwrite(data, 1, size, file_) != size) {
    const int err = errno;
    throw IoError(target_, "write failed: " + errno_text(err));
  }
}

void AtomicFile::commit() {
  const bool flushed = std::fflush(file_) == 0 && ::fsync(::fileno(file_)) == 0;
  const int err = errno;
  const bool closed = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!flushed || !closed) throw IoError(target_, "write failed: " + errno_text(err));
  if (std::rename(temp_.c_str(), resolved_.c_str()) != 0) {
    const int rename_err = errno;
    throw IoError(target_, "cannot replace the file: " + errno_text(rename_err));
  }
  committed_ = true;
  unregister_temporary(slot_);
  slot_ = -1;
}

}  // namespace cloudforge::io::detail

namespace cloudforge {

std::string write_problem(const std::string& path, bool force) {
  return io::detail::write_target_problem(path, force);
}

void remove_temporary_files() noexcept {
  for (auto& slot : io::detail::g_slots) {
    if (slot.state.load() == io::detail::kLive) ::unlink(slot.path);
  }
}

}  // namespace cloudforge
