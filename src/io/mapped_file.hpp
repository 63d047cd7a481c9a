#pragma once
// Read-only memory map of a whole file (internal to io/).
#include <cstddef>
#include <span>
#include <string>

namespace cloudforge::io_detail {

class MappedFile {
 public:
  // Maps `path`; throws IoError naming the file when it is missing, unreadable or a directory.
  explicit MappedFile(const std::string& path);
  ~MappedFile();
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;

  std::span<const std::byte> bytes() const { return {data_, size_}; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  const std::byte* data_ = nullptr;
  std::size_t size_ = 0;
};

}  // namespace cloudforge::io_detail
