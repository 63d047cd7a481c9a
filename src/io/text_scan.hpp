#pragma once
// Line and token scanning over an in-memory text, with exact number parsing (internal to io/).
#include <charconv>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace cloudforge::io::detail {

// Walks a text line by line; line numbers are 1-based.
class LineScanner {
 public:
  explicit LineScanner(std::string_view text) : text_(text) {}
  LineScanner(std::span<const std::byte> bytes)
      : text_(reinterpret_cast<const char*>(bytes.data()), bytes.size()) {}

  // Next line without its "\n" or "\r\n"; false at the end of the text.
  bool next(std::string_view& line);
  std::size_t line_number() const { return line_; }
  // Byte offset just after the last line returned (where the next line starts).
  std::size_t offset() const { return pos_; }
  bool at_end() const { return pos_ >= text_.size(); }

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
  std::size_t line_ = 0;
};

// Splits on spaces and tabs (and commas/semicolons when `csv`), skipping empty tokens.
void split_tokens(std::string_view line, std::vector<std::string_view>& out, bool csv = false);
std::string_view trim(std::string_view s);
std::string lowercase(std::string_view s);

// Exact parses of a whole token (a leading '+' and nan/inf spellings accepted for floats).
bool parse_number(std::string_view token, float& value);
bool parse_number(std::string_view token, double& value);
bool parse_number(std::string_view token, std::int64_t& value);
bool parse_number(std::string_view token, std::uint64_t& value);

// Appends the shortest text that reads back to exactly `value` ("nan", "inf", "-inf" too).
void append_number(std::string& out, float value);
void append_number(std::string& out, double value);
void append_number(std::string& out, std::int64_t value);
void append_number(std::string& out, std::uint64_t value);

}  // namespace cloudforge::io::detail
