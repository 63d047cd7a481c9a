#pragma once
// PLY row sources: one interface over binary bytes and ascii tokens, so row logic is written
// once, and the row packing and skipping written over it (internal to io/).
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/scalar_type.hpp"
#include "io/field_codec.hpp"
#include "io/ply/ply_header.hpp"
#include "io/ply/ply_values.hpp"
#include "io/text_scan.hpp"

namespace cloudforge::io::detail::ply {

inline std::string quoted(std::string_view s) {
  return "\"" + std::string(s) + "\"";
}

class BinarySource {
 public:
  BinarySource(std::span<const std::byte> bytes, std::size_t pos, bool swap, std::string_view file)
      : bytes_(bytes), pos_(pos), swap_(swap), file_(file) {}

  std::size_t position() const { return pos_; }
  void begin_row() {}
  void end_row() {}

  // Copies a scalar's bytes as stored (the column decoders swap them later).
  void read_raw(ScalarType type, std::byte* out) {
    const std::size_t size = scalar_size(type);
    need(size);
    std::memcpy(out, bytes_.data() + pos_, size);
    pos_ += size;
  }

  void skip_scalar(ScalarType type) {
    need(scalar_size(type));
    pos_ += scalar_size(type);
  }

  std::int64_t read_integer(ScalarType type) {
    need(scalar_size(type));
    const std::byte* p = bytes_.data() + pos_;
    pos_ += scalar_size(type);
    return with_scalar_type(type, [&](auto tag) {
      using T = decltype(tag);
      return to_int64(swap_ ? load_value<T, true>(p) : load_value<T, false>(p));
    });
  }

  double read_real(ScalarType type) {
    need(scalar_size(type));
    const std::byte* p = bytes_.data() + pos_;
    pos_ += scalar_size(type);
    return with_scalar_type(type, [&](auto tag) {
      using T = decltype(tag);
      return static_cast<double>(swap_ ? load_value<T, true>(p) : load_value<T, false>(p));
    });
  }

  // The list's item count, checked against the bytes left so no caller over-reserves.
  std::uint64_t read_list_count(const PlyProperty& list) {
    const std::size_t at = pos_;
    const std::int64_t count = read_integer(list.count_type);
    if (count < 0) fail_at(at, "list " + list.name + " has a negative count");
    const auto items = static_cast<std::uint64_t>(count);
    if (items > remaining() / scalar_size(list.type)) {
      fail_at(at, "list " + list.name + " declares " + std::to_string(items) + " items but only " +
                      std::to_string(remaining()) + " bytes are left");
    }
    return items;
  }

  void skip_values(ScalarType type, std::uint64_t count) {
    const std::size_t size = static_cast<std::size_t>(count) * scalar_size(type);
    need(size);
    pos_ += size;
  }

  [[noreturn]] void fail(const std::string& message) const { fail_at(pos_, message); }

 private:
  std::size_t remaining() const { return bytes_.size() - pos_; }

  void need(std::size_t size) const {
    if (size > remaining()) {
      fail("unexpected end of data: need " + std::to_string(size) + " bytes, " +
           std::to_string(remaining()) + " left");
    }
  }

  [[noreturn]] void fail_at(std::size_t at, const std::string& message) const {
    throw IoError(std::string(file_), PositionKind::Byte, at, message);
  }

  std::span<const std::byte> bytes_;
  std::size_t pos_;
  bool swap_;
  std::string_view file_;
};

// Where the ascii data section lies, to turn a row's address into its line number on error.
struct AsciiText {
  std::string_view data;  // from the first data line to the end of the file
  std::size_t header_lines = 0;
  std::string_view file;

  std::size_t line_of(const char* p) const {
    const auto before = static_cast<std::size_t>(p - data.data());
    return header_lines + 1 +
           static_cast<std::size_t>(std::count(data.begin(), data.begin() + before, '\n'));
  }
};

// The tokens of one ascii line, consumed property by property.
class AsciiRowSource {
 public:
  AsciiRowSource(const AsciiText& text, std::string_view element)
      : text_(text), element_(element) {}

  void load(std::string_view line) {
    line_ = line;
    io::detail::split_tokens(line, tokens_);
    next_ = 0;
  }
  void begin_row() {}
  void end_row() {
    if (next_ != tokens_.size()) {
      fail("line has " + std::to_string(tokens_.size()) + " values, expected " +
           std::to_string(next_) + " for element " + std::string(element_));
    }
  }

  // Parses a scalar into native byte order.
  void read_raw(ScalarType type, std::byte* out) {
    const std::string_view token = next_token();
    if (!io::detail::parse_scalar(token, type, out)) {
      fail("invalid " + std::string(io::detail::ply_type_name(type)) + " value " + quoted(token));
    }
  }

  void skip_scalar(ScalarType type) {
    std::byte scratch[8];
    read_raw(type, scratch);
  }

  std::int64_t read_integer(ScalarType type) {
    std::byte value[8];
    read_raw(type, value);
    return with_scalar_type(type, [&](auto tag) {
      using T = decltype(tag);
      return to_int64(load_value<T, false>(value));
    });
  }

  double read_real(ScalarType type) {
    std::byte value[8];
    read_raw(type, value);
    return load_as_double(type, value);
  }

  std::uint64_t read_list_count(const PlyProperty& list) {
    const std::int64_t count = read_integer(list.count_type);
    if (count < 0) fail("list " + list.name + " has a negative count");
    const auto items = static_cast<std::uint64_t>(count);
    if (items > tokens_.size() - next_) {
      fail("list " + list.name + " declares " + std::to_string(items) + " items but the line has " +
           std::to_string(tokens_.size() - next_) + " more values");
    }
    return items;
  }

  void skip_values(ScalarType type, std::uint64_t count) {
    for (std::uint64_t i = 0; i < count; ++i) skip_scalar(type);
  }

  [[noreturn]] void fail(const std::string& message) const {
    throw IoError(std::string(text_.file), PositionKind::Line, text_.line_of(line_.data()),
                  message);
  }

 private:
  std::string_view next_token() {
    if (next_ >= tokens_.size()) {
      fail("line has only " + std::to_string(tokens_.size()) + " values, too few for element " +
           std::string(element_));
    }
    return tokens_[next_++];
  }

  const AsciiText& text_;
  std::string_view element_;
  std::string_view line_;
  std::vector<std::string_view> tokens_;
  std::size_t next_ = 0;
};

// Packs a row's scalars into `out` (a row of the element's scalars) and drops its lists.
template <typename Source>
void pack_row(Source& source, const PlyElement& element, std::byte* out) {
  std::size_t offset = 0;
  for (const PlyProperty& p : element.properties) {
    if (p.is_list) {
      source.skip_values(p.type, source.read_list_count(p));
    } else {
      source.read_raw(p.type, out + offset);
      offset += scalar_size(p.type);
    }
  }
}

template <typename Source>
void skip_row(Source& source, const PlyElement& element) {
  for (const PlyProperty& p : element.properties) {
    if (p.is_list) {
      source.skip_values(p.type, source.read_list_count(p));
    } else {
      source.skip_scalar(p.type);
    }
  }
}

}  // namespace cloudforge::io::detail::ply
