#pragma once
// The PLY header: its elements and properties, parsed once and shared by the reader and the
// writer (internal to io/).
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "cloudforge/core/scalar_type.hpp"
#include "cloudforge/io/format.hpp"

namespace cloudforge::io::detail {

struct PlyProperty {
  std::string name;
  ScalarType type = ScalarType::Float32;  // the scalar type, or a list's item type
  bool is_list = false;
  ScalarType count_type = ScalarType::UInt8;  // a list's count type (always an integer type)
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;
  std::size_t line = 0;  // header line of the "element" keyword, for error messages

  bool has_lists() const;
  // Bytes per row when every property is a scalar (binary encodings).
  std::size_t scalar_stride() const;
  // The fewest bytes a binary row can take (lists empty), so that a declared count can be checked
  // against the bytes left before anything is allocated.
  std::size_t min_binary_row_size() const;
  const PlyProperty* find(std::string_view property) const;
};

struct PlyHeader {
  Encoding encoding = Encoding::Ascii;  // Ascii, Binary (little endian) or BinaryBigEndian
  std::string version;
  std::vector<std::string> comments;  // comment and obj_info lines
  std::vector<PlyElement> elements;
  std::size_t data_offset = 0;   // first byte after the end_header line
  std::size_t header_lines = 0;  // lines up to and including end_header

  const PlyElement* find(std::string_view element) const;
};

// Parses the header at the start of `bytes`; throws IoError naming `file` and the header line.
PlyHeader parse_ply_header(std::span<const std::byte> bytes, std::string_view file);

// The type for a PLY type name (char uchar short ushort int uint float double, the sized
// int8..float64 spellings, and int64/uint64 as an extension); nullopt when unknown.
std::optional<ScalarType> ply_type_from_name(std::string_view name);
// The classic PLY name of a type ("char", "uchar", ... "double"; "int64"/"uint64" for 8-byte
// integers, which classic PLY lacks).
std::string_view ply_type_name(ScalarType type);

// Byte order helpers shared by the reader's and the writer's inner loops (inlined, no dispatch).
inline std::uint8_t swap_bytes(std::uint8_t v) {
  return v;
}
inline std::uint16_t swap_bytes(std::uint16_t v) {
  return __builtin_bswap16(v);
}
inline std::uint32_t swap_bytes(std::uint32_t v) {
  return __builtin_bswap32(v);
}
inline std::uint64_t swap_bytes(std::uint64_t v) {
  return __builtin_bswap64(v);
}

template <std::size_t Size>
struct UnsignedOfSize;
template <>
struct UnsignedOfSize<1> {
  using type = std::uint8_t;
};
template <>
struct UnsignedOfSize<2> {
  using type = std::uint16_t;
};
template <>
struct UnsignedOfSize<4> {
  using type = std::uint32_t;
};
template <>
struct UnsignedOfSize<8> {
  using type = std::uint64_t;
};

// Reads a T at an unaligned address, reversing its bytes when Swap.
template <typename T, bool Swap>
inline T load_value(const std::byte* p) {
  using U = typename UnsignedOfSize<sizeof(T)>::type;
  U bits;
  std::memcpy(&bits, p, sizeof(U));
  if constexpr (Swap) bits = swap_bytes(bits);
  T value;
  std::memcpy(&value, &bits, sizeof(T));
  return value;
}

// Copies one `Size`-byte value per row between strided buffers, reversing bytes when Swap.
template <std::size_t Size, bool Swap>
inline void copy_strided(const std::byte* src, std::size_t src_step, std::byte* dst,
                         std::size_t dst_step, std::size_t rows) {
  using U = typename UnsignedOfSize<Size>::type;
  for (std::size_t i = 0; i < rows; ++i) {
    U bits;
    std::memcpy(&bits, src + i * src_step, Size);
    if constexpr (Swap) bits = swap_bytes(bits);
    std::memcpy(dst + i * dst_step, &bits, Size);
  }
}

// Calls f(T{}) with T the C++ type of `type`, so one generic body serves every scalar type.
template <typename F>
decltype(auto) with_scalar_type(ScalarType type, F&& f) {
  switch (type) {
    case ScalarType::Int8:
      return f(std::int8_t{});
    case ScalarType::UInt8:
      return f(std::uint8_t{});
    case ScalarType::Int16:
      return f(std::int16_t{});
    case ScalarType::UInt16:
      return f(std::uint16_t{});
    case ScalarType::Int32:
      return f(std::int32_t{});
    case ScalarType::UInt32:
      return f(std::uint32_t{});
    case ScalarType::Int64:
      return f(std::int64_t{});
    case ScalarType::UInt64:
      return f(std::uint64_t{});
    case ScalarType::Float32:
      return f(float{});
    case ScalarType::Float64:
      break;
  }
  return f(double{});
}

}  // namespace cloudforge::io::detail
