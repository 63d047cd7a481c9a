#pragma once
// Output file written beside its target and renamed into place on commit(), so a failed or
// interrupted write never leaves a truncated file nor destroys an existing one (internal to io/).
#include <cstddef>
#include <cstdio>
#include <string>
#include <string_view>

namespace cloudforge::io_detail {

class AtomicFile {
 public:
  // Creates a temporary file in the target's directory; throws IoError when it cannot.
  explicit AtomicFile(const std::string& target);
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
  std::string target_;
  std::string temp_;
  std::FILE* file_ = nullptr;
  bool committed_ = false;
};

}  // namespace cloudforge::io_detail
