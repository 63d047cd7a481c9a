// Where LOD caches live, reading them back and writing them atomically.
#include "cloudforge/viewer/lod_cache.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <random>

#include "cloudforge/core/content_hash.hpp"
#include "cloudforge/core/error.hpp"

namespace cloudforge::viewer {
namespace {

namespace fs = std::filesystem;

// A cache file mapped read-only (no copy: node blobs are served straight from the page cache,
// and only the pages of the nodes asked for are read); empty when it is not a readable file.
class MappedFile {
 public:
  explicit MappedFile(const fs::path& path) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return;
    struct stat st {};
    if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0) {
      size_ = static_cast<std::size_t>(st.st_size);
      void* map = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE, fd, 0);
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

// Writes the source's new stamp over the old in the cache header (outside its checksum): a
// reader that sees it half written finds no match and re-hashes, nothing worse.
void refresh_stamp(const fs::path& place, std::span<const std::byte> bytes,
                   const SourceStamp& stamp) {
  constexpr off_t kStampOffset = 72;
  const auto old = peek_lod_cache_key(bytes);
  if (!old || old->stamp == stamp) return;
  const int fd = ::open(place.c_str(), O_WRONLY | O_CLOEXEC);
  if (fd < 0) return;  // read-only: it is re-hashed next time, still correct
  const std::uint64_t words[3] = {stamp.mtime_ns, stamp.inode, stamp.device};
  [[maybe_unused]] const ssize_t n = ::pwrite(fd, words, sizeof(words), kStampOffset);
  ::close(fd);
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

std::pair<std::uint64_t, SourceStamp> source_stamp(const fs::path& file) {
  struct stat st {};
  if (::stat(file.c_str(), &st) != 0) throw IoError(file.string(), "cannot stat");
  const auto mtime = static_cast<std::uint64_t>(st.st_mtim.tv_sec) * 1000000000u +
                     static_cast<std::uint64_t>(st.st_mtim.tv_nsec);
  return {static_cast<std::uint64_t>(st.st_size),
          SourceStamp{mtime, static_cast<std::uint64_t>(st.st_ino),
                      static_cast<std::uint64_t>(st.st_dev)}};
}

std::vector<fs::path> lod_cache_places(const fs::path& file, std::vector<std::string>* notes) {
  const char* mode = std::getenv("CLOUDFORGE_LOD_CACHE");
  const std::string_view where = mode ? mode : "";
  if (where == "off") return {};
  std::vector<fs::path> places;
  if (where != "user") places.push_back(lod_cache_beside(file));
  places.push_back(lod_cache_in_user_dir(file));
  if (!where.empty() && where != "user" && where != "beside") {
    notes->push_back("CLOUDFORGE_LOD_CACHE=" + std::string(where) +
                     " is not off, user or beside; using beside");
  }
  return places;
}

std::span<const std::byte> LodCacheFile::node_blob(std::size_t node) const {
  const BlobRange& blob = contents_.blobs.at(node);
  if (!check_node_blob(bytes_, blob)) {
    std::error_code ec;
    fs::remove(path_, ec);  // the next open rebuilds it
    throw IoError(path_.string(), "LOD cache damaged (node " + std::to_string(node) +
                                      "); removed: open the file again to rebuild it");
  }
  return bytes_.subspan(blob.offset, blob.size);
}

std::shared_ptr<const LodCacheFile> open_lod_cache(const fs::path& file, const LodOptions& options,
                                                   std::vector<std::string>* notes) {
  const auto [size, stamp] = source_stamp(file);
  for (const fs::path& place : lod_cache_places(file, notes)) {
    std::error_code ec;
    if (!fs::exists(place, ec)) continue;
    std::string why = "not a readable file";
    auto mapped = std::make_shared<MappedFile>(place);
    if (mapped->ok()) {
      auto key = peek_lod_cache_key(mapped->bytes());
      if (key && key->file_size == size && key->stamp != stamp) {
        // Touched, copied or moved: the same bytes keep the cache (and its stamp is refreshed).
        key->content_hash = hash_file_content(file);
        key->stamp = stamp;
      }
      key = key.value_or(LodCacheKey{});
      key->file_size = size;  // a cache of another size is refused below
      key->options = options;
      if (auto contents = decode_lod_cache(mapped->bytes(), *key, &why)) {
        refresh_stamp(place, mapped->bytes(), stamp);
        const auto bytes = mapped->bytes();
        return std::make_shared<const LodCacheFile>(place, std::move(mapped), bytes,
                                                    std::move(*contents));
      }
    }
    notes->push_back("ignoring LOD cache " + place.string() + " (" + why + "); rebuilding");
  }
  return nullptr;
}

std::shared_ptr<const LodCacheFile> write_lod_cache(const fs::path& file,
                                                    const std::vector<std::byte>& bytes,
                                                    std::vector<std::string>* notes) {
  const std::vector<fs::path> places = lod_cache_places(file, notes);
  std::string why = "no cache place (CLOUDFORGE_LOD_CACHE=off)";
  for (const fs::path& place : places) {
    if (place != places.back() && !folder_writable(place.parent_path())) continue;
    if (!write_atomically(place, bytes, &why)) continue;
    auto mapped = std::make_shared<MappedFile>(place);
    const auto key = peek_lod_cache_key(bytes);
    auto contents =
        mapped->ok() && key ? decode_lod_cache(mapped->bytes(), *key, &why) : std::nullopt;
    if (!contents) break;
    const auto view = mapped->bytes();
    return std::make_shared<const LodCacheFile>(place, std::move(mapped), view,
                                                std::move(*contents));
  }
  if (!places.empty()) notes->push_back("LOD cache not kept: " + why);
  return nullptr;
}

}  // namespace cloudforge::viewer
