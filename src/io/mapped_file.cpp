#include "io/mapped_file.hpp"

#include <cerrno>
#include <cstring>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cloudforge/core/error.hpp"
#include "core/fresh_array.hpp"

namespace cloudforge::io::detail {
namespace {

[[noreturn]] void fail_open(const std::string& path, int err) {
  if (err == ENOENT) throw IoError(path, "no such file");
  if (err == EACCES) throw IoError(path, "permission denied");
  throw IoError(path, std::string("cannot open: ") + std::strerror(err));
}

// Reads exactly `size` bytes from the start of `fd` (pread, restarting on short reads).
bool read_all(int fd, std::byte* out, std::size_t size) {
  std::size_t done = 0;
  while (done < size) {
    const ssize_t got = ::pread(fd, out + done, size - done, static_cast<off_t>(done));
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) return false;
    done += static_cast<std::size_t>(got);
  }
  return true;
}

const char* file_kind(mode_t mode) {
  if (S_ISDIR(mode)) return "is a directory, not a file";
  if (S_ISFIFO(mode)) return "is a FIFO (named pipe), not a regular file";
  if (S_ISSOCK(mode)) return "is a socket, not a regular file";
  if (S_ISCHR(mode)) return "is a character device, not a regular file";
  if (S_ISBLK(mode)) return "is a block device, not a regular file";
  return "is not a regular file";
}

}  // namespace

int open_regular_file(const std::string& path, std::size_t* size) {
  // O_NONBLOCK: opening a FIFO read-only would otherwise wait for a writer forever.
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) fail_open(path, errno);
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const int err = errno;
    ::close(fd);
    fail_open(path, err);
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd);
    throw IoError(path, file_kind(st.st_mode));
  }
  ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
  if (size != nullptr) *size = static_cast<std::size_t>(st.st_size);
  return fd;
}

MappedFile::MappedFile(const std::string& path) : path_(path) {
  const int fd = open_regular_file(path, &size_);
  if (size_ == 0) {
    ::close(fd);
    return;
  }
  if (size_ <= kReadLimit) {
    buffer_.reset(new std::byte[size_]);  // default-initialised: the read is the first touch
    core::detail::advise_huge_pages(buffer_.get(), size_);
    const bool ok = read_all(fd, buffer_.get(), size_);
    const int err = errno;
    ::close(fd);
    if (!ok) throw IoError(path, std::string("read failed: ") + std::strerror(err));
    data_ = buffer_.get();
    return;
  }
  void* p = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
  const int err = errno;
  ::close(fd);
  if (p == MAP_FAILED) throw IoError(path, std::string("cannot map: ") + std::strerror(err));
  ::madvise(p, size_, MADV_SEQUENTIAL);
  data_ = static_cast<const std::byte*>(p);
  mapped_ = true;
}

MappedFile::~MappedFile() {
  if (mapped_) ::munmap(const_cast<std::byte*>(data_), size_);
}

}  // namespace cloudforge::io::detail
