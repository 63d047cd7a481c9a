#pragma once
// Reading parts of a file without mapping it (internal to io/): a header's first bytes, then a
// data block straight into its destination array, one copy from the page cache.
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace cloudforge::io::detail {

struct FileHead {
  std::vector<std::byte> bytes;  // the first bytes of the file (at most the size asked for)
  std::size_t file_size = 0;
};

// The first `max_bytes` of a regular file, or nullopt when it cannot be read (the general
// reading path then reports why); throws IoError when it is missing or not a regular file.
std::optional<FileHead> read_head(const std::string& path, std::size_t max_bytes);

// Reads `size` bytes at `offset` into `out`; throws IoError naming the file and the offset.
void read_range(const std::string& path, std::size_t offset, std::size_t size, void* out);

}  // namespace cloudforge::io::detail
