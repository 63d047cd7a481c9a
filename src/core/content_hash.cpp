// Four independent multiply-xorshift lanes per block (the multiplies overlap, so a core hashes
// faster than memory delivers), blocks of 4 MiB hashed in parallel and folded left to right.
#include "cloudforge/core/content_hash.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstring>
#include <vector>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"

namespace cloudforge {
namespace {

constexpr std::uint64_t kOdd = 0x9e3779b97f4a7c15ull;  // odd: the multiply is a bijection
constexpr std::uint64_t kOdd2 = 0xd6e8feb86659fd93ull;
constexpr std::size_t kBlock = std::size_t{4} << 20;

// Bijective in w for a fixed h, so two words differing anywhere give different states.
inline std::uint64_t mix(std::uint64_t h, std::uint64_t w) {
  h = (h ^ w) * kOdd;
  return h ^ (h >> 29);
}

inline std::uint64_t finish(std::uint64_t h) {
  h ^= h >> 32;
  h *= kOdd2;
  h ^= h >> 29;
  h *= kOdd;
  return h ^ (h >> 32);
}

std::uint64_t hash_block(const unsigned char* p, std::size_t size, std::uint64_t seed) {
  std::uint64_t lane[4] = {seed, seed + kOdd, seed + 2 * kOdd, seed + 3 * kOdd};
  std::size_t i = 0;
  for (; i + 32 <= size; i += 32) {
    std::uint64_t w[4];
    std::memcpy(w, p + i, 32);
    for (int l = 0; l < 4; ++l) lane[l] = mix(lane[l], w[l]);
  }
  std::uint64_t h = mix(mix(mix(mix(size, lane[0]), lane[1]), lane[2]), lane[3]);
  for (; i + 8 <= size; i += 8) {
    std::uint64_t w;
    std::memcpy(&w, p + i, 8);
    h = mix(h, w);
  }
  for (; i < size; ++i) h = mix(h, p[i] | 0x100u);  // the marker bit tells 0 from absent
  return finish(h);
}

}  // namespace

std::uint64_t content_hash(std::span<const std::byte> bytes) {
  const auto* p = reinterpret_cast<const unsigned char*>(bytes.data());
  const std::size_t blocks = (bytes.size() + kBlock - 1) / kBlock;
  std::vector<std::uint64_t> partial(blocks);
  parallel_for(blocks, 1, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      const std::size_t lo = i * kBlock;
      partial[i] = hash_block(p + lo, std::min(kBlock, bytes.size() - lo), i);
    }
  });
  std::uint64_t h = mix(kOdd2, bytes.size());
  for (const std::uint64_t part : partial) h = mix(h, part);
  return finish(h);
}

std::uint64_t hash_file_content(const std::filesystem::path& file) {
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw IoError(file.string(), "cannot open to hash it");
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    ::close(fd);
    throw IoError(file.string(), "cannot stat to hash it");
  }
  const auto size = static_cast<std::size_t>(st.st_size);
  if (size == 0) {
    ::close(fd);
    return content_hash({});
  }
  void* map = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE, fd, 0);
  ::close(fd);
  if (map == MAP_FAILED) throw IoError(file.string(), "cannot map to hash it");
  ::madvise(map, size, MADV_SEQUENTIAL);
  const std::uint64_t h = content_hash({static_cast<const std::byte*>(map), size});
  ::munmap(map, size);
  return h;
}

}  // namespace cloudforge
