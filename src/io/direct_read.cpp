#include "io/direct_read.hpp"

#include <cerrno>
#include <cstring>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cloudforge/core/error.hpp"
#include "io/mapped_file.hpp"

namespace cloudforge::io::detail {
namespace {

// pread until `size` bytes are in or the file ends; returns the bytes read.
std::size_t pread_all(int fd, std::byte* out, std::size_t size, std::size_t offset) {
  std::size_t done = 0;
  while (done < size) {
    const ssize_t got = ::pread(fd, out + done, size - done, static_cast<off_t>(offset + done));
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) break;
    done += static_cast<std::size_t>(got);
  }
  return done;
}

}  // namespace

std::optional<FileHead> read_head(const std::string& path, std::size_t max_bytes) {
  FileHead h;
  const int fd = open_regular_file(path, &h.file_size);  // throws for a missing file or a FIFO
  std::optional<FileHead> head;
  h.bytes.resize(std::min(max_bytes, h.file_size));
  if (pread_all(fd, h.bytes.data(), h.bytes.size(), 0) == h.bytes.size()) head = std::move(h);
  ::close(fd);
  return head;
}

void read_range(const std::string& path, std::size_t offset, std::size_t size, void* out) {
  const int fd = open_regular_file(path);
  const std::size_t got = pread_all(fd, static_cast<std::byte*>(out), size, offset);
  ::close(fd);
  if (got != size) {
    throw IoError(path, PositionKind::Byte, offset + got, "the file ended while reading its data");
  }
}

}  // namespace cloudforge::io::detail
