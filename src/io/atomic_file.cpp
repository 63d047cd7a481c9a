#include "io/atomic_file.hpp"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include <sys/stat.h>
#include <unistd.h>

#include "cloudforge/core/error.hpp"

namespace cloudforge::io_detail {
namespace {

std::string errno_text(int err) { return std::strerror(err); }

}  // namespace

AtomicFile::AtomicFile(const std::string& target) : target_(target) {
  const std::filesystem::path target_path(target);
  std::error_code ec;
  if (std::filesystem::is_directory(target_path, ec)) {
    throw IoError(target, "is a directory, cannot write a file there");
  }
  const std::filesystem::path dir =
      target_path.has_parent_path() ? target_path.parent_path() : std::filesystem::path(".");
  std::string pattern = (dir / ("." + target_path.filename().string() + ".tmp-XXXXXX")).string();
  const int fd = ::mkstemp(pattern.data());
  if (fd < 0) {
    const int err = errno;
    throw IoError(target, "cannot create a file in " + dir.string() + ": " + errno_text(err));
  }
  temp_ = pattern;
  // mkstemp creates 0600; give the result the permissions a plain create would.
  const mode_t mask = ::umask(0);
  ::umask(mask);
  ::fchmod(fd, 0666 & ~mask);
  file_ = ::fdopen(fd, "wb");
  if (file_ == nullptr) {
    ::close(fd);
    ::unlink(temp_.c_str());
    throw IoError(target, "cannot open temporary file");
  }
  std::setvbuf(file_, nullptr, _IOFBF, 1 << 20);
}

AtomicFile::~AtomicFile() {
  if (file_ != nullptr) std::fclose(file_);
  if (!committed_ && !temp_.empty()) ::unlink(temp_.c_str());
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
  if (std::rename(temp_.c_str(), target_.c_str()) != 0) {
    const int rename_err = errno;
    throw IoError(target_, "cannot replace the file: " + errno_text(rename_err));
  }
  committed_ = true;
}

}  // namespace cloudforge::io_detail
