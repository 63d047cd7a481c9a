#pragma once
// A fast 64-bit hash of bytes (not cryptographic): keys caches by what a file holds rather than
// by its name or date. Blocks are hashed in parallel and combined in order, so the value does
// not depend on the thread count.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>

namespace cloudforge {

std::uint64_t content_hash(std::span<const std::byte> bytes);

// content_hash of a file's bytes, read through mmap. Throws IoError when it cannot be read.
std::uint64_t hash_file_content(const std::filesystem::path& file);

}  // namespace cloudforge
