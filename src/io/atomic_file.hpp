#pragma once
// Output file written beside its target and renamed into place on commit(), so a failed or
// interrupted write never leaves a truncated file nor destroys an existing one (internal to io/).
#include <cstddef>
#include <cstdio>
#include <string>
#include <string_view>

namespace cloudforge::io::detail {

struct AtomicFileOptions {
  bool force = false;  // replace a target we may not write to (read-only)
};

class AtomicFile {
 public:
  // Creates a temporary file in the target's directory, registered for remove_temporary_files().
  // A symlink target is followed (the file it names is replaced, the link stays); an existing
  // target's mode (and owner, where permitted) is given to the new file. Throws IoError for a
  // directory or other non-regular target, a read-only one without `force`, or an unwritable
  // folder.
  explicit AtomicFile(const std::string& target, const AtomicFileOptions& options = {});
  // Removes the temporary file unless commit() succeeded.
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  void write(const void* data, std::size_t size);
  void write(std::string_view text) { write(text.data(), text.size()); }
  // Flushes, syncs and renames over the target; throws IoError on failure.
  void commit();
  const std::string& target() const { return target_; }

 private:
  std::string target_;    // as given (for messages)
  std::string resolved_;  // the file actually replaced: target_ with symlinks followed
  std::string temp_;
  std::FILE* file_ = nullptr;
  int slot_ = -1;  // registry slot of temp_, -1 when not registered
  bool committed_ = false;
};

}  // namespace cloudforge::io::detail
