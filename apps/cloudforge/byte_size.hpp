#pragma once
// Sizes on the command line: "512MiB", "2GiB", "1.5G", "0".
#include <cstdint>
#include <string>

namespace cloudforge::cli {

// Bytes in `text` (units B, KiB, MiB, GiB, TiB; K, M, G, T mean the same; case ignored; a bare
// number other than 0 is refused, as its unit would be a guess); throws InvalidArgument naming
// `flag`.
std::uint64_t parse_byte_size(const std::string& text, const char* flag);
// "2.0 GiB", "12.3 MiB", "512 B".
std::string byte_size_text(std::uint64_t bytes);

}  // namespace cloudforge::cli
