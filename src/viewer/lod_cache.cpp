// Where LOD caches live, reading them back and writing them atomically.
#include "cloudforge/viewer/lod_cache.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <random>

#include "cloudforge/core/error.hpp"
#include "cloudforge/viewer/content_hash.hpp"

namespace cloudforge::viewer {
namespace {

namespace fs = std::filesystem;

// A cache file mapped read-only (no copy: the tree is decoded straight from the page cache);
// empty when it is not a readable regular file.
class MappedFile {
 public:
  explicit MappedFile(const fs::path& path) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return;
    struct stat st {};
    if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0) {
      size_ = static_cast<std::size_t>(st.st_size);
      void* map = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
      data_ = map == MAP_FAILED ? nullptr : map;
    }
    ::close(fd);
  }
  ~MappedFile() {
    if (data_) ::munmap(data_, size_);
  }
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  bool ok() const { return data_ != nullptr; }
  std::span<const std::byte> bytes() const { return {static_cast<const std::byte*>(data_), size_}; }

 private:
  void* data_ = nullptr;
  std::size_t size_ = 0;
};

// Written under a temporary name in the same folder, then renamed: a reader sees the old file
// or the whole new one, never a partial one (and a crash leaves at most a stray temporary).
bool write_atomically(const fs::path& path, std::span<const std::byte> bytes, std::string* why) {
  std::error_code ec;
  fs::create_directories(path.parent_path(), ec);
  const fs::path temporary = path.string() + ".tmp-" + std::to_string(::getpid()) + "-" +
                             std::to_string(std::random_device{}());
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) {
    *why = "cannot create " + temporary.string();
    return false;
  }
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n <= 0) break;
    done += static_cast<std::size_t>(n);
  }
  const bool closed = ::close(fd) == 0;
  if (done != bytes.size() || !closed || std::rename(temporary.c_str(), path.c_str()) != 0) {
    fs::remove(temporary, ec);
    *why = "cannot write " + path.string() + " (disk full or read-only?)";
    return false;
  }
  return true;
}

bool folder_writable(const fs::path& folder) {
  return ::access(folder.empty() ? "." : folder.c_str(), W_OK) == 0;
}

std::string hex(std::uint64_t v) {
  char text[17];
  std::snprintf(text, sizeof(text), "%016llx", static_cast<unsigned long long>(v));
  return text;
}

}  // namespace

fs::path lod_cache_beside(const fs::path& file) {
  return file.parent_path() / ("." + file.filename().string() + ".cloudforge-lod");
}

fs::path lod_cache_in_user_dir(const fs::path& file) {
  fs::path root;
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && fs::path(xdg).is_absolute()) {
    root = xdg;
  } else if (const char* home = std::getenv("HOME"); home && *home) {
    root = fs::path(home) / ".cache";
  } else {
    root = fs::temp_directory_path();
  }
  // Two files of one name in different folders get different caches.
  const std::string where = fs::absolute(file).lexically_normal().string();
  const std::uint64_t tag = content_hash(std::as_bytes(std::span(where.data(), where.size())));
  return root / "cloudforge" / (hex(tag) + "-" + file.filename().string() + ".cloudforge-lod");
}

CachedLod cached_lod_tree(const fs::path& file, std::span<const Eigen::Vector3f> points,
                          const LodOptions& options) {
  CachedLod out;
  LodCacheKey key;
  key.content_hash = hash_file_content(file);
  key.file_size = fs::file_size(file);
  key.cloud_size = points.size();
  key.options = options;
  std::vector<fs::path> places;
  const char* mode = std::getenv("CLOUDFORGE_LOD_CACHE");
  const std::string_view where = mode ? mode : "";
  if (where == "off") {
    out.tree = build_lod_tree(points, options);
    return out;
  }
  if (where != "user") places.push_back(lod_cache_beside(file));
  places.push_back(lod_cache_in_user_dir(file));
  if (!where.empty() && where != "user" && where != "beside") {
    out.notes.push_back("CLOUDFORGE_LOD_CACHE=" + std::string(where) +
                        " is not off, user or beside; using beside");
  }
  for (const fs::path& place : places) {
    std::error_code ec;
    if (!fs::exists(place, ec)) continue;
    std::string why = "not a readable file";
    if (const MappedFile mapped(place); mapped.ok()) {
      if (auto tree = decode_lod_cache(mapped.bytes(), key, &why)) {
        out.tree = std::move(*tree);
        out.from_cache = true;
        return out;
      }
    }
    out.notes.push_back("ignoring LOD cache " + place.string() + " (" + why + "); rebuilding");
  }
  out.tree = build_lod_tree(points, options);
  const std::vector<std::byte> bytes = encode_lod_cache(out.tree, key);
  std::string why;
  for (const fs::path& place : places) {
    if (place != places.back() && !folder_writable(place.parent_path())) continue;
    if (write_atomically(place, bytes, &why)) return out;
  }
  out.notes.push_back("LOD cache not kept: " + why);
  return out;
}

}  // namespace cloudforge::viewer
